cmake_minimum_required(VERSION 3.18)
project(ilnet VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(ILNET_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(ILNET_BUILD_TESTS "Build the tests" ON)
option(ILNET_BUILD_BENCHMARKS "Build the micro-benchmarks" ON)
option(ILNET_NATIVE "Optimise for the building machine's CPU (-march=native); off: portable, oneDNN still picks its kernels at run time" OFF)
option(ILNET_BUILD_PYTHON "Build the Python module (python/)" ON)
option(ILNET_FUZZ "Build the libFuzzer targets of tests/fuzz (clang; scripts/fuzz.sh)" OFF)

if(ILNET_SANITIZE)
  # -g1: line tables, enough for the reports' file:line, without the full
  # debug info of -g (an ASan translation unit compiled 18% faster, its
  # object 60% smaller).
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined -g1)
  add_link_options(-fsanitize=address,undefined)
endif()
add_compile_options(-Wall -Wextra)
if(ILNET_NATIVE)
  add_compile_options(-march=native)
  add_compile_definitions(ILNET_NATIVE_BUILD)  # no run-time CPU dispatch (src/util/cpu_dispatch.hpp)
endif()

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
# Installed binaries find the libraries in ../lib; build-tree ones use the build RPATH.
set(CMAKE_INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}")

find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs videoio tracking)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(Threads REQUIRED)
find_package(dnnl 2 REQUIRED)
# Debian's oneDNN runs on OpenMP (libgomp); the heads' element-wise loops share its threads.
find_package(OpenMP REQUIRED COMPONENTS CXX)
find_package(PkgConfig REQUIRED)
pkg_check_modules(MATIO REQUIRED IMPORTED_TARGET matio)
# .mat files are checked (compressed variables inflated) before libmatio reads them.
find_package(ZLIB REQUIRED)

# The core library (ilnet::ilnet): data, the CNN engine and models, the
# trackers, running one over a sequence, and the OTB scorer. The evaluator
# (ilnet::eval) sits on it; ilnet_testing holds what only the tests and
# benchmarks use (reference layers, random weights) and is not installed.
add_library(ilnet SHARED
  src/util/error.cpp
  src/util/box.cpp
  src/util/threads.cpp
  src/util/deep_stack.cpp
  src/data/box_file.cpp
  src/data/sequence.cpp
  src/data/frame_files.cpp
  src/data/datasets.cpp
  src/data/format_helpers.cpp
  src/data/format_uav123.cpp
  src/data/format_lasot.cpp
  src/data/format_got10k.cpp
  src/data/format_trackingnet.cpp
  src/data/format_vot.cpp
  src/data/sequence_meta.cpp
  src/data/frame_source.cpp
  src/data/output_files.cpp
  src/track/opencv_trackers.cpp
  src/track/factory.cpp
  src/track/run.cpp
  src/track/score_map_image.cpp
  src/track/heads.cpp
  src/track/samples.cpp
  src/track/feature_region.cpp
  src/track/box_ops.cpp
  src/track/localisation.cpp
  src/track/patch_features.cpp
  src/track/learner.cpp
  src/track/online_tracker.cpp
  src/track/redetection.cpp
  src/track/first_frame_maps.cpp
  src/track/ilnet_tracker.cpp
  src/track/ilnet_candidates.cpp
  src/track/mdnet_tracker.cpp
  src/track/params.cpp
  src/track/box_regressor.cpp
  src/track/scale_filter.cpp
  src/eval/otb_eval.cpp
  src/nn/graph.cpp
  src/nn/engine.cpp
  src/nn/channel_means.cpp
  src/nn/graph_backbone.cpp
  src/nn/vggm.cpp
  src/nn/import_matconvnet.cpp
  src/nn/import_tfjs.cpp
  src/nn/import_tflite.cpp
  src/nn/backbones.cpp
)
add_library(ilnet::ilnet ALIAS ilnet)
set_target_properties(ilnet PROPERTIES VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR}.${PROJECT_VERSION_MINOR}
  EXPORT_NAME ilnet)
target_include_directories(ilnet PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}> PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_compile_definitions(ilnet PRIVATE ILNET_DEFAULT_MODELS_DIR="${CMAKE_SOURCE_DIR}/models"
  ILNET_DEFAULT_SHARED_DIR="${CMAKE_SOURCE_DIR}/../shared")
# The public headers use OpenCV's core types only.
target_link_libraries(ilnet PUBLIC opencv_core
  PRIVATE ${OpenCV_LIBS} nlohmann_json::nlohmann_json Threads::Threads DNNL::dnnl OpenMP::OpenMP_CXX PkgConfig::MATIO
  ZLIB::ZLIB ${CMAKE_DL_LIBS})

add_library(ilnet_eval SHARED
  src/eval/report.cpp
  src/eval/box_errors.cpp
  src/eval/summarize.cpp
  src/eval/plots.cpp
  src/eval/evaluate.cpp
  src/eval/eval_runs.cpp
  src/eval/run_files.cpp
  src/eval/shards.cpp
  src/eval/result_export.cpp
)
add_library(ilnet::eval ALIAS ilnet_eval)
set_target_properties(ilnet_eval PROPERTIES VERSION ${PROJECT_VERSION}
  SOVERSION ${PROJECT_VERSION_MAJOR}.${PROJECT_VERSION_MINOR} EXPORT_NAME eval)
target_include_directories(ilnet_eval PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(ilnet_eval PUBLIC ilnet PRIVATE ${OpenCV_LIBS} nlohmann_json::nlohmann_json Threads::Threads)

add_library(ilnet_testing STATIC src/nn/reference.cpp src/nn/random_weights.cpp)
target_include_directories(ilnet_testing PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(ilnet_testing PUBLIC ilnet)

# The CLI quiets FFmpeg's log (a process-wide setting, so the application's, not the library's).
pkg_check_modules(AVUTIL REQUIRED IMPORTED_TARGET libavutil)
add_executable(ilnet_cli apps/main.cpp apps/signals.cpp apps/cmd_track.cpp apps/cmd_score.cpp apps/cmd_eval.cpp
  apps/cmd_models.cpp)
set_target_properties(ilnet_cli PROPERTIES OUTPUT_NAME ilnet-core RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
target_link_libraries(ilnet_cli PRIVATE ilnet ilnet_eval nlohmann_json::nlohmann_json CLI11::CLI11 Threads::Threads PkgConfig::AVUTIL)
# build/ilnet sets the OpenMP wait policy before ilnet-core (and libgomp, which
# reads it only at load time) starts: apps/launcher.cpp.
add_executable(ilnet_launcher apps/launcher.cpp)
set_target_properties(ilnet_launcher PROPERTIES OUTPUT_NAME ilnet RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
add_dependencies(ilnet_launcher ilnet_cli)

# Not in sanitizer builds: an uninstrumented interpreter cannot load the module.
if(ILNET_BUILD_PYTHON AND NOT ILNET_SANITIZE)
  # Debian's python3 (which the setup's numpy and OpenCV packages are for),
  # not whatever python3 comes first in PATH.
  if(NOT DEFINED PYTHON_EXECUTABLE AND EXISTS /usr/bin/python3)
    set(PYTHON_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "The Python the module is built for and tested with")
  endif()
  add_subdirectory(python)
endif()
if(ILNET_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(ILNET_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
if(ILNET_FUZZ)
  add_subdirectory(tests/fuzz)
endif()

# ---- install: the libraries, headers, CLI, models and a CMake package -------
# find_package(ilnet) + target_link_libraries(app ilnet::ilnet [ilnet::eval]);
# tests/find_package builds such a consumer against an installed tree.
install(TARGETS ilnet ilnet_eval EXPORT ilnetTargets
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR}
  INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(DIRECTORY include/ilnet DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(TARGETS ilnet_cli ilnet_launcher RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
# The fetched models (scripts/fetch_models.sh), found at run time by
# default_models_dir(): <prefix>/share/ilnet/models.
install(DIRECTORY models/ DESTINATION ${CMAKE_INSTALL_DATADIR}/ilnet/models OPTIONAL PATTERN npm EXCLUDE)
set(ILNET_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/ilnet)
install(EXPORT ilnetTargets NAMESPACE ilnet:: DESTINATION ${ILNET_CMAKE_DIR})
export(EXPORT ilnetTargets NAMESPACE ilnet:: FILE ${CMAKE_BINARY_DIR}/ilnetTargets.cmake)
configure_package_config_file(cmake/ilnetConfig.cmake.in ${CMAKE_BINARY_DIR}/ilnetConfig.cmake
  INSTALL_DESTINATION ${ILNET_CMAKE_DIR})
write_basic_package_version_file(${CMAKE_BINARY_DIR}/ilnetConfigVersion.cmake COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_BINARY_DIR}/ilnetConfig.cmake ${CMAKE_BINARY_DIR}/ilnetConfigVersion.cmake
  DESTINATION ${ILNET_CMAKE_DIR})
