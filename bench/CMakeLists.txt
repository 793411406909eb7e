find_package(benchmark REQUIRED)
add_executable(ilnet_bench bench_otb_eval.cpp)
target_link_libraries(ilnet_bench PRIVATE ilnet benchmark::benchmark)
