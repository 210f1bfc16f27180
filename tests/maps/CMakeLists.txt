mnav_add_test(test_maps SOURCES test_motion_map.cpp test_motion_map_extra.cpp LIBS mnav_core mnav_maps)
