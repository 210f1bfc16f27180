mnav_add_test(test_core
  SOURCES test_geometry.cpp test_scene.cpp test_scenario.cpp test_training_families.cpp test_run.cpp test_roadmap.cpp test_live.cpp
  LIBS mnav_core mnav_baselines mnav_sensors)
