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
  test_evaluate.cpp
  test_layers.cpp
  test_models.cpp
  test_vggm.cpp
  test_tflite.cpp
  test_ilnet_parts.cpp
  test_cnn_trackers.cpp
  test_threads.cpp
)
target_link_libraries(ilnet_tests PRIVATE ilnet GTest::gtest_main OpenMP::OpenMP_CXX nlohmann_json::nlohmann_json PkgConfig::MATIO ${OpenCV_LIBS})
target_include_directories(ilnet_tests PRIVATE ${CMAKE_SOURCE_DIR}/src ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(ilnet_tests PRIVATE
  ILNET_CLI="$<TARGET_FILE:ilnet_launcher>"
  ILNET_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
add_dependencies(ilnet_tests ilnet_cli ilnet_launcher)
gtest_discover_tests(ilnet_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 900)
