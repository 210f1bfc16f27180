# A consumer project: find_package(mnav) and link the exported targets, so
# the installation cannot rot (OMPL's tests/cmake_export habit).
cmake_minimum_required(VERSION 3.21)
project(mnav_consumer LANGUAGES CXX)
find_package(mnav 0.1 REQUIRED)
add_executable(consumer consumer.cpp)
target_link_libraries(consumer PRIVATE mnav::core mnav::baselines)
target_compile_features(consumer PRIVATE cxx_std_20)
