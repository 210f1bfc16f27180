# Tests, one folder per module; each folder's CMakeLists adds its programs
# with mnav_add_test. Labels: unit, golden, plugin, export, statistical.
find_package(GTest REQUIRED)
include(GoogleTest)

function(mnav_add_test name)
  cmake_parse_arguments(ARG "" "LABEL" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest GTest::gtest_main)
  target_compile_options(${name} PRIVATE ${MNAV_WARNINGS} ${MNAV_FP_FLAGS})
  target_compile_definitions(${name} PRIVATE
    MNAV_SOURCE_DIR="${PROJECT_SOURCE_DIR}" MNAV_BINARY_DIR="${PROJECT_BINARY_DIR}")
  if(NOT ARG_LABEL)
    set(ARG_LABEL unit)
  endif()
  gtest_discover_tests(${name} PROPERTIES LABELS ${ARG_LABEL} DISCOVERY_TIMEOUT 60)
endfunction()

foreach(module core sensors maps baselines policies apps)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/CMakeLists.txt
     AND ((module STREQUAL "apps" AND TARGET mnav) OR TARGET mnav_${module}))
    add_subdirectory(${module})
  endif()
endforeach()
if(TARGET mnav_python)
  add_subdirectory(python)
endif()
# Scenes shared by tests of several modules (scenarios/tight/).
if(TARGET mnav_baselines)
  add_subdirectory(scenes)
endif()
