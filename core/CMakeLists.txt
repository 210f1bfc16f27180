# mnav::core — scene, kinematics, collision (FCL), geometry (CGAL), registry,
# plugin loader, scenario files, metrics, episode runner, output files. Pictures
# are mnav::render's (render/): the core does not link cairo.
add_library(mnav_core SHARED
  src/check.cpp
  src/collision_fcl.cpp
  src/error.cpp
  src/generators.cpp
  src/generators_training.cpp
  src/geometry.cpp
  src/geometry_cgal.cpp
  src/hash.cpp
  src/interfaces.cpp
  src/io.cpp
  src/limits.cpp
  src/metrics.cpp
  src/neighbors.cpp
  src/parallel.cpp
  src/params.cpp
  src/plugin_loader.cpp
  src/provenance.cpp
  src/roadmap.cpp
  src/scenario_shape.cpp
  src/scenario_text.cpp
  src/scenario_write.cpp
  src/scenario_yaml.cpp
  src/scene.cpp
  src/scene_queries.cpp
  src/simulation.cpp)
mnav_module(core)
# Deadlines against runaway input (yaml-cpp loops) stretch by a sanitized
# build's slowdown (deadline_scale(), parallel.hpp): ThreadSanitizer 5-15x,
# AddressSanitizer 2-3x. Only this file needs to know.
if(MNAV_SANITIZE MATCHES "thread")
  set_source_files_properties(src/parallel.cpp PROPERTIES COMPILE_DEFINITIONS MNAV_SANITIZED=10)
elseif(MNAV_SANITIZE)
  set_source_files_properties(src/parallel.cpp PROPERTIES COMPILE_DEFINITIONS MNAV_SANITIZED=3)
endif()
# The commit this build comes from (provenance.hpp, git_commit()): checked at
# every build, the header rewritten only when it changes.
set(MNAV_BUILD_INFO ${PROJECT_BINARY_DIR}/generated/mnav_build_info.h)
add_custom_target(mnav_build_info
  COMMAND ${CMAKE_COMMAND} -DSRC=${PROJECT_SOURCE_DIR} -DOUT=${MNAV_BUILD_INFO} -P ${PROJECT_SOURCE_DIR}/cmake/build_info.cmake
  BYPRODUCTS ${MNAV_BUILD_INFO}
  COMMENT "Recording the git commit"
  VERBATIM)
add_dependencies(mnav_core mnav_build_info)
set_source_files_properties(src/provenance.cpp PROPERTIES
  COMPILE_DEFINITIONS "MNAV_VERSION_STRING=\"${PROJECT_VERSION}\""
  OBJECT_DEPENDS ${MNAV_BUILD_INFO})
target_include_directories(mnav_core PRIVATE ${PROJECT_BINARY_DIR}/generated)
# The plugin SDK header travels with the core.
target_include_directories(mnav_core PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/plugins/include>)
# -ffp-contract=off (MNAV_FP_FLAGS) is private to mnav's own targets and to
# plugins built with mnav_add_plugin: an embedder's flags are its own.
target_link_libraries(mnav_core
  PUBLIC Threads::Threads
  PRIVATE fcl CGAL::CGAL yaml-cpp nlohmann_json::nlohmann_json ${CMAKE_DL_LIBS})
