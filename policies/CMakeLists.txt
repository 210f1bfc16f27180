# mnav::policies — learned policies (local-drl, deepmnavigate) and the PPO
# trainer. libtorch stays in the sources here (a few translation units).
find_package(Torch REQUIRED)
add_library(mnav_policies SHARED
  src/learned_policy.cpp
  src/network.cpp
  src/observation.cpp
  src/ppo.cpp
  src/train_config.cpp
  src/weights.cpp)
mnav_module(policies)
target_link_libraries(mnav_policies
  PUBLIC mnav_core mnav_sensors mnav_maps
  PRIVATE ${TORCH_LIBRARIES} nlohmann_json::nlohmann_json yaml-cpp PkgConfig::CAIRO)
target_compile_definitions(mnav_policies PRIVATE
  MNAV_SOURCE_MODELS_DIR="${PROJECT_SOURCE_DIR}/models"
  MNAV_INSTALL_MODELS_DIR="${CMAKE_INSTALL_FULL_DATADIR}/mnav/models")
# libtorch's headers are not ours to lint.
target_compile_options(mnav_policies PRIVATE -Wno-pedantic -Wno-shadow=local)
if(EXISTS ${PROJECT_SOURCE_DIR}/models)
  install(DIRECTORY ${PROJECT_SOURCE_DIR}/models/ DESTINATION ${CMAKE_INSTALL_DATADIR}/mnav/models)
endif()
