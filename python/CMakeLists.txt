# The Python module `ilnet` (python/ilnet + the native _ilnet), built into
# <build>/python/ilnet (PYTHONPATH=<build>/python) and installed under
# ILNET_PYTHON_INSTALL_DIR. Debian's python3-dev, pybind11-dev and numpy.
find_package(pybind11 2.6 CONFIG REQUIRED)
pybind11_add_module(ilnet_python MODULE ilnet_module.cpp)
set(ILNET_PYTHON_INSTALL_DIR ${CMAKE_INSTALL_LIBDIR}/python3/dist-packages CACHE PATH
  "Where `cmake --install` puts the ilnet Python package (relative to the prefix)")
file(RELATIVE_PATH ilnet_py_to_lib /${ILNET_PYTHON_INSTALL_DIR}/ilnet /${CMAKE_INSTALL_LIBDIR})
set_target_properties(ilnet_python PROPERTIES OUTPUT_NAME _ilnet
  LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/python/ilnet
  INSTALL_RPATH "$ORIGIN/${ilnet_py_to_lib}")
target_link_libraries(ilnet_python PRIVATE ilnet ilnet_eval ${OpenCV_LIBS})
set(ILNET_PY_SOURCES ilnet/__init__.py ilnet/toolkits.py)
foreach(f ${ILNET_PY_SOURCES})
  configure_file(${f} ${CMAKE_BINARY_DIR}/python/${f} COPYONLY)
endforeach()
install(TARGETS ilnet_python LIBRARY DESTINATION ${ILNET_PYTHON_INSTALL_DIR}/ilnet)
install(FILES ${ILNET_PY_SOURCES} DESTINATION ${ILNET_PYTHON_INSTALL_DIR}/ilnet)
