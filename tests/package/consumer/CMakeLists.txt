# A stand-alone project that uses the installed evaluation library, as another VO project
# would: find_package(idvo) and link idvo::evaluate. No LibTorch, OpenCV or HDF5.
cmake_minimum_required(VERSION 3.22)
project(idvo_consumer LANGUAGES CXX)
find_package(idvo 0.1 REQUIRED)
add_executable(consumer main.cc)
target_link_libraries(consumer PRIVATE idvo::evaluate)
