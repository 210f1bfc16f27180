# mnav::core — scene, kinematics, collision (FCL), geometry (CGAL), registry,
# plugin loader, scenario files, metrics, episode runner.
add_library(mnav_core SHARED
  src/collision_fcl.cpp
  src/error.cpp
  src/generators.cpp
  src/geometry.cpp
  src/geometry_cgal.cpp
  src/interfaces.cpp
  src/io.cpp
  src/metrics.cpp
  src/parallel.cpp
  src/params.cpp
  src/plugin_loader.cpp
  src/render_cairo.cpp
  src/scenario_yaml.cpp
  src/scene.cpp
  src/simulation.cpp)
add_library(mnav::core ALIAS mnav_core)
generate_export_header(mnav_core
  BASE_NAME MNAV_CORE
  EXPORT_MACRO_NAME MNAV_CORE_API
  EXPORT_FILE_NAME ${PROJECT_BINARY_DIR}/include/mnav/core/export.hpp)
target_include_directories(mnav_core PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/plugins/include>
  $<BUILD_INTERFACE:${PROJECT_BINARY_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_options(mnav_core PRIVATE ${MNAV_WARNINGS} ${MNAV_FP_FLAGS})
target_compile_options(mnav_core PUBLIC -ffp-contract=off)
target_link_libraries(mnav_core
  PUBLIC Threads::Threads
  PRIVATE fcl CGAL::CGAL yaml-cpp nlohmann_json::nlohmann_json PkgConfig::CAIRO ${CMAKE_DL_LIBS})
set_target_properties(mnav_core PROPERTIES
  OUTPUT_NAME mnav_core
  VERSION ${PROJECT_VERSION}
  SOVERSION ${PROJECT_VERSION_MAJOR}.${PROJECT_VERSION_MINOR}
  EXPORT_NAME core)
install(TARGETS mnav_core EXPORT mnavTargets
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
