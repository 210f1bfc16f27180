# mnav::policies — learned policies (local-drl, deepmnavigate) and the PPO
# trainer. libtorch stays in the sources here (a few translation units).
#
# The sources are compiled once as an object library; the shared library is
# made of those objects, and the tests link the same objects directly, so
# they can reach the module's private classes (network, weights) without
# exporting them.
# The trainer draws its reward curve with mnav::render.
if(NOT TARGET mnav_render)
  message(STATUS "mnav: the policies module is not built (it needs render, left out by MNAV_SKIP_MODULES)")
  return()
endif()
find_package(Torch REQUIRED)
add_library(mnav_policies_objects OBJECT
  src/assist.cpp
  src/learned_policy.cpp
  src/map_cnn.cpp
  src/network.cpp
  src/environment.cpp
  src/observation.cpp
  src/saliency.cpp
  src/ppo.cpp
  src/ppo_rollout.cpp
  src/train_dir.cpp
  src/train_config.cpp
  src/weights.cpp)
target_include_directories(mnav_policies_objects PUBLIC
  ${CMAKE_CURRENT_SOURCE_DIR}/include ${CMAKE_CURRENT_SOURCE_DIR}/src ${PROJECT_BINARY_DIR}/include)
target_link_libraries(mnav_policies_objects PUBLIC
  mnav_core mnav_render mnav_sensors mnav_maps ${TORCH_LIBRARIES} nlohmann_json::nlohmann_json yaml-cpp)
file(RELATIVE_PATH MNAV_LIB_TO_MODELS ${CMAKE_INSTALL_FULL_LIBDIR} ${CMAKE_INSTALL_FULL_DATADIR}/mnav/models)
target_compile_definitions(mnav_policies_objects PRIVATE
  MNAV_LIB_TO_MODELS="${MNAV_LIB_TO_MODELS}"
  mnav_policies_EXPORTS
  MNAV_SOURCE_MODELS_DIR="${PROJECT_SOURCE_DIR}/models"
  MNAV_INSTALL_MODELS_DIR="${CMAKE_INSTALL_FULL_DATADIR}/mnav/models")
# libtorch's headers are not ours to lint.
target_compile_options(mnav_policies_objects PRIVATE ${MNAV_WARNINGS} ${MNAV_FP_FLAGS} -Wno-pedantic -Wno-shadow=local)
set_target_properties(mnav_policies_objects PROPERTIES POSITION_INDEPENDENT_CODE ON)

add_library(mnav_policies SHARED $<TARGET_OBJECTS:mnav_policies_objects>)
mnav_module(policies)
target_link_libraries(mnav_policies
  PUBLIC mnav_core mnav_sensors mnav_maps
  PRIVATE mnav_render ${TORCH_LIBRARIES} yaml-cpp)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/models/ DESTINATION ${CMAKE_INSTALL_DATADIR}/mnav/models)
