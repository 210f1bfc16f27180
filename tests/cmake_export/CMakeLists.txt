# A consumer project: find_package(mnav) and link the exported targets, so
# the installation cannot rot (OMPL's tests/cmake_export habit).
cmake_minimum_required(VERSION 3.21)
project(mnav_consumer LANGUAGES CXX)
find_package(mnav 0.2 REQUIRED COMPONENTS core baselines render)
if(NOT mnav_PLUGIN_ABI_VERSION MATCHES "^[0-9]+$")
  message(FATAL_ERROR "mnav_PLUGIN_ABI_VERSION is '${mnav_PLUGIN_ABI_VERSION}'")
endif()
# mnav's floating-point flags are its own, not forced on this project.
get_target_property(_opts mnav::core INTERFACE_COMPILE_OPTIONS)
if(_opts MATCHES "ffp-contract")
  message(FATAL_ERROR "mnav::core forces ${_opts} on its consumers")
endif()
add_executable(consumer consumer.cpp)
target_link_libraries(consumer PRIVATE mnav::core mnav::baselines)
# The configuration's ABI version is the header's.
target_compile_definitions(consumer PRIVATE MNAV_CONFIG_ABI=${mnav_PLUGIN_ABI_VERSION})
target_compile_features(consumer PRIVATE cxx_std_20)

# The render component: pictures without the mnav tool, and the core's link
# interface free of cairo (only mnav::render draws).
get_target_property(_core_links mnav::core INTERFACE_LINK_LIBRARIES)
if(_core_links MATCHES "[Cc][Aa][Ii][Rr][Oo]")
  message(FATAL_ERROR "mnav::core links ${_core_links}")
endif()
add_executable(render_consumer render_consumer.cpp)
target_link_libraries(render_consumer PRIVATE mnav::core mnav::render mnav::baselines)
target_compile_features(render_consumer PRIVATE cxx_std_20)
