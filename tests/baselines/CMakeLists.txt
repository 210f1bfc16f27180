mnav_add_test(test_baselines
  SOURCES test_orca_lp.cpp test_orca_half_planes.cpp test_orca_scenes.cpp test_nh_orca.cpp test_orca_reference.cpp
  LIBS mnav_core mnav_baselines)
mnav_add_test(test_baselines_statistical
  SOURCES test_nh_orca_statistical.cpp
  LIBS mnav_core mnav_baselines
  LABEL statistical)
mnav_add_test(test_roadmap_scenes
  SOURCES test_roadmap_scenes.cpp
  LIBS mnav_core mnav_baselines
  LABEL statistical)
