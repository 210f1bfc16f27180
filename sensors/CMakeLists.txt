# mnav::sensors — the 2-D laser scanner.
add_library(mnav_sensors SHARED
  src/laser2d.cpp
  src/register.cpp)
mnav_module(sensors)
target_link_libraries(mnav_sensors PUBLIC mnav_core)
