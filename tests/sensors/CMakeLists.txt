mnav_add_test(test_sensors SOURCES test_laser2d.cpp LIBS mnav_core mnav_sensors)
