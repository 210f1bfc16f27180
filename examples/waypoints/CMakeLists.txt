# A waypoint-following planner that embeds mnav (docs/embedding.md): build
# it against an installed mnav with
#   cmake -S examples/waypoints -B build-wp -DCMAKE_PREFIX_PATH=PREFIX && cmake --build build-wp
cmake_minimum_required(VERSION 3.21)
project(mnav_waypoints LANGUAGES CXX)
find_package(mnav 0.2 REQUIRED)
add_executable(waypoints waypoints.cpp)
target_link_libraries(waypoints PRIVATE mnav::core mnav::baselines)
target_compile_features(waypoints PRIVATE cxx_std_20)
