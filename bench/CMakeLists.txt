find_package(benchmark REQUIRED)
find_package(OpenCV 4 REQUIRED COMPONENTS dnn)
add_executable(ilnet_bench bench_otb_eval.cpp bench_backbones.cpp bench_heads.cpp)
target_include_directories(ilnet_bench PRIVATE ${CMAKE_SOURCE_DIR}/src ${CMAKE_SOURCE_DIR}/tests)
target_link_libraries(ilnet_bench PRIVATE ilnet ilnet_eval ilnet_testing OpenMP::OpenMP_CXX benchmark::benchmark DNNL::dnnl ${OpenCV_LIBS})
# The scale filter alone, given the truth's centres (its size error apart
# from the tracker's).
add_executable(ilnet_scale_filter_bench scale_filter_bench.cpp)
target_include_directories(ilnet_scale_filter_bench PRIVATE ${CMAKE_SOURCE_DIR}/src)
target_link_libraries(ilnet_scale_filter_bench PRIVATE ilnet CLI11::CLI11 ${OpenCV_LIBS})
