find_package(GTest REQUIRED)
find_package(OpenCV 4 REQUIRED COMPONENTS dnn)
include(GoogleTest)

add_executable(ilnet_tests
  test_box_file.cpp
  test_sequence.cpp
  test_datasets.cpp
  test_benchmark_metrics.cpp
  test_eval_datasets.cpp
  test_otb_eval.cpp
  test_trackers.cpp
  test_report.cpp
  test_cli.cpp
  test_cli_outputs.cpp
  test_cli_faults.cpp
  test_evaluate.cpp
  test_layers.cpp
  test_models.cpp
  test_vggm.cpp
  test_tflite.cpp
  test_ilnet_parts.cpp
  test_heads.cpp
  test_redetection.cpp
  test_cnn_trackers.cpp
  test_ilnet_behaviour.cpp
  test_threads.cpp
  test_box_regressor.cpp
  test_scale_filter.cpp
  test_box_errors.cpp
  test_public_api.cpp
  test_eval_shards.cpp
)
target_link_libraries(ilnet_tests PRIVATE ilnet ilnet_eval ilnet_testing DNNL::dnnl GTest::gtest_main OpenMP::OpenMP_CXX nlohmann_json::nlohmann_json PkgConfig::MATIO ${OpenCV_LIBS})
target_include_directories(ilnet_tests PRIVATE ${CMAKE_SOURCE_DIR}/src ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(ilnet_tests PRIVATE
  ILNET_CLI="$<TARGET_FILE:ilnet_launcher>"
  ILNET_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
add_dependencies(ilnet_tests ilnet_cli ilnet_launcher)
# The OpenMP wait policy of the ilnet launcher (apps/launcher.cpp), which a
# test process does not go through: ctest runs tests side by side, and
# libgomp's default spinning then takes the cores from the other test (a
# test ran 4x slower beside another). libgomp reads it at load: it must be
# in the environment the test starts with.
set(ILNET_TEST_OMP_ENV "GOMP_SPINCOUNT=3000")
gtest_discover_tests(ilnet_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 900 ENVIRONMENT "${ILNET_TEST_OMP_ENV}")
# The fuzz corpora replayed through the fuzz targets' checks (tests/fuzz, built
# here as plain functions instead of libFuzzer entry points).
set(ILNET_FUZZ_REPLAY_SOURCES fuzz/fuzz_box_file.cpp fuzz/fuzz_otb_meta.cpp fuzz/fuzz_toolkit_annotations.cpp
  fuzz/fuzz_tfjs.cpp fuzz/fuzz_tflite.cpp fuzz/fuzz_matconvnet.cpp fuzz/fuzz_eval_files.cpp fuzz/fuzz_dataset_files.cpp)
target_sources(ilnet_tests PRIVATE test_fuzz_corpus.cpp ${ILNET_FUZZ_REPLAY_SOURCES})
set_source_files_properties(${ILNET_FUZZ_REPLAY_SOURCES} PROPERTIES COMPILE_DEFINITIONS ILNET_FUZZ_REPLAY)

# The install-and-consume and Slurm tests are not in sanitizer builds: they
# test the CMake package and the Slurm scripts, not the C++ (the library and
# CLI they drive are covered by the suite above). Under the sanitizers they
# took 95 of the suite's 2,422 test seconds (166c2ad).
if(NOT ILNET_SANITIZE)
  # find_package(ilnet) from an installed tree (tests/find_package); the
  # installed Python module is imported too where it is built.
  set(ILNET_CONSUMER_PYTHON "")
  if(ILNET_BUILD_PYTHON)
    set(ILNET_CONSUMER_PYTHON "-DPYTHON=${PYTHON_EXECUTABLE}" "-DPYTHON_DIR=${ILNET_PYTHON_INSTALL_DIR}")
  endif()
  add_test(NAME Package.ConsumerBuildsAgainstTheInstalledTree
    COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${CMAKE_BINARY_DIR} -DSOURCE_DIR=${CMAKE_SOURCE_DIR}
            ${ILNET_CONSUMER_PYTHON}
            -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/find_package_test -P ${CMAKE_SOURCE_DIR}/tests/find_package/check.cmake)
  set_tests_properties(Package.ConsumerBuildsAgainstTheInstalledTree PROPERTIES TIMEOUT 600)

  # scripts/slurm/eval.sbatch on a real single-node Slurm started by the test
  # (tests/slurm; exit 77 = skipped, with the reason, where it cannot start).
  add_test(NAME Slurm.TwoTaskArrayMergesIntoTheSingleProcessSummary
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/slurm/slurm_eval_test.sh $<TARGET_FILE:ilnet_launcher> ${CMAKE_SOURCE_DIR}
            ${CMAKE_SOURCE_DIR}/../shared/data/otb ${CMAKE_CURRENT_BINARY_DIR}/slurm_test)
  set_tests_properties(Slurm.TwoTaskArrayMergesIntoTheSingleProcessSummary PROPERTIES TIMEOUT 900 SKIP_RETURN_CODE 77)
endif()

# The Python module's tests (python/, tests/python). Not in sanitizer builds:
# the interpreter is not instrumented, so the module cannot load there (the
# C++ it wraps is covered by the suite above).
if(ILNET_BUILD_PYTHON AND NOT ILNET_SANITIZE)
  add_test(NAME Python.Module COMMAND ${PYTHON_EXECUTABLE} -m unittest discover -v -s ${CMAKE_CURRENT_SOURCE_DIR}/python)
  set_tests_properties(Python.Module PROPERTIES TIMEOUT 900 ENVIRONMENT
    "PYTHONPATH=${CMAKE_BINARY_DIR}/python;ILNET_CLI=$<TARGET_FILE:ilnet_launcher>;ILNET_SOURCE_DIR=${CMAKE_SOURCE_DIR};${ILNET_TEST_OMP_ENV}")
endif()
