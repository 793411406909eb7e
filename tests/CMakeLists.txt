find_package(GTest REQUIRED)
find_package(OpenCV 4 REQUIRED COMPONENTS dnn)
include(GoogleTest)

add_executable(ilnet_tests
  test_box_file.cpp
  test_sequence.cpp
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
  test_redetection.cpp
  test_cnn_trackers.cpp
  test_threads.cpp
  test_box_regressor.cpp
)
target_link_libraries(ilnet_tests PRIVATE ilnet GTest::gtest_main OpenMP::OpenMP_CXX nlohmann_json::nlohmann_json PkgConfig::MATIO ${OpenCV_LIBS})
target_include_directories(ilnet_tests PRIVATE ${CMAKE_SOURCE_DIR}/src ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(ilnet_tests PRIVATE
  ILNET_CLI="$<TARGET_FILE:ilnet_launcher>"
  ILNET_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
add_dependencies(ilnet_tests ilnet_cli ilnet_launcher)
gtest_discover_tests(ilnet_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 900)
# The fuzz corpora replayed through the fuzz targets' checks (tests/fuzz, built
# here as plain functions instead of libFuzzer entry points).
set(ILNET_FUZZ_REPLAY_SOURCES fuzz/fuzz_box_file.cpp fuzz/fuzz_otb_meta.cpp fuzz/fuzz_toolkit_annotations.cpp
  fuzz/fuzz_tfjs.cpp fuzz/fuzz_tflite.cpp fuzz/fuzz_matconvnet.cpp)
target_sources(ilnet_tests PRIVATE test_fuzz_corpus.cpp ${ILNET_FUZZ_REPLAY_SOURCES})
set_source_files_properties(${ILNET_FUZZ_REPLAY_SOURCES} PROPERTIES COMPILE_DEFINITIONS ILNET_FUZZ_REPLAY)
