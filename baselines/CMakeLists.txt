# mnav::baselines — straight-to-goal, ORCA, NH-ORCA.
add_library(mnav_baselines SHARED
  src/register.cpp
  src/straight.cpp)
mnav_module(baselines)
target_link_libraries(mnav_baselines PUBLIC mnav_core)
