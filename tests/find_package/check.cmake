# The find_package test (fmt's find-package-test is the model): installs the
# build tree into a fresh prefix, builds tests/find_package against it with
# CMAKE_PREFIX_PATH only, and runs the consumer and the installed CLI; with
# PYTHON, imports the installed module with PYTHONPATH at its folder only.
#   cmake -DBUILD_DIR=... -DSOURCE_DIR=... -DWORK_DIR=... [-DCONSUMER_FLAGS=...]
#         [-DPYTHON=... -DPYTHON_DIR=<relative to the prefix>] -P check.cmake
foreach(var BUILD_DIR SOURCE_DIR WORK_DIR)
  if(NOT DEFINED ${var})
    message(FATAL_ERROR "check.cmake: -D${var}= is required")
  endif()
endforeach()
set(prefix ${WORK_DIR}/prefix)
set(consumer_build ${WORK_DIR}/consumer)
file(REMOVE_RECURSE ${WORK_DIR})

function(run what)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "${what} failed (${rc}):\n${out}\n${err}")
  endif()
  message(STATUS "${what}: ok\n${out}")
endfunction()

run("install" ${CMAKE_COMMAND} --install ${BUILD_DIR} --prefix ${prefix})
run("configure the consumer" ${CMAKE_COMMAND} -S ${SOURCE_DIR}/tests/find_package -B ${consumer_build}
    -G Ninja -DCMAKE_PREFIX_PATH=${prefix} -DCMAKE_BUILD_TYPE=Release "-DCMAKE_CXX_FLAGS=${CONSUMER_FLAGS}"
    "-DCMAKE_EXE_LINKER_FLAGS=${CONSUMER_FLAGS}")
run("build the consumer" ${CMAKE_COMMAND} --build ${consumer_build})
# Run away from both trees, so nothing is found through the source or build folder.
execute_process(COMMAND ${consumer_build}/consumer WORKING_DIRECTORY ${WORK_DIR} RESULT_VARIABLE rc
                OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "the consumer failed (${rc}):\n${out}\n${err}")
endif()
if(NOT out MATCHES "models: ${prefix}/[^\n]*share/ilnet/models")
  message(FATAL_ERROR "the consumer did not read the installed models:\n${out}")
endif()
message(STATUS "consumer:\n${out}")
run("installed CLI" ${prefix}/bin/ilnet models --check)
if(PYTHON)
  # The module must come from the prefix and read the prefix's models.
  set(script "import ilnet, sys; print(ilnet.__file__); print(ilnet.default_models_dir()); \
t = ilnet.create_tracker('ilnet', seed=0, model=ilnet.load_model('mobilenetv3')); print(t.name)")
  execute_process(COMMAND ${CMAKE_COMMAND} -E env --unset=ILNET_MODELS PYTHONPATH=${prefix}/${PYTHON_DIR}
                          ${PYTHON} -c "${script}"
                  WORKING_DIRECTORY ${WORK_DIR} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0 OR NOT out MATCHES "^${prefix}/${PYTHON_DIR}/ilnet/__init__.py\n${prefix}/[^\n]*share/ilnet/models\nilnet")
    message(FATAL_ERROR "the installed Python module did not import from the prefix (${rc}):\n${out}\n${err}")
  endif()
  message(STATUS "installed Python module:\n${out}")
endif()
file(REMOVE_RECURSE ${WORK_DIR})
