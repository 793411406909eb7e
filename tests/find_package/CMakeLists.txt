# A project outside ilnet's build that uses the installed package, as an
# application would (run by tests/find_package/check.cmake).
cmake_minimum_required(VERSION 3.18)
project(ilnet_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
find_package(ilnet 0.1 REQUIRED)
find_package(OpenCV 4 REQUIRED COMPONENTS imgproc)  # the consumer draws its frames itself
add_executable(consumer consumer.cpp)
target_link_libraries(consumer PRIVATE ilnet::ilnet ilnet::eval opencv_imgproc)
