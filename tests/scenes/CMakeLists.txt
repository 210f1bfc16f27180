# The tight-space test scenes (scenarios/tight/) and statistical runs of
# policies on them; the runner is tests/common/tight_scenes.hpp.
mnav_add_test(test_scenes
  SOURCES test_tight_scenes.cpp
  LIBS mnav_core)
target_include_directories(test_scenes PRIVATE ${PROJECT_SOURCE_DIR}/tests/common)
mnav_add_test(test_scenes_statistical
  SOURCES test_tight_scenes_statistical.cpp
  LIBS mnav_core mnav_baselines
  LABEL statistical)
target_include_directories(test_scenes_statistical PRIVATE ${PROJECT_SOURCE_DIR}/tests/common)
