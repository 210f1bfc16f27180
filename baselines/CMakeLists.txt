# mnav::baselines — straight-to-goal, ORCA, NH-ORCA.
find_package(NLopt REQUIRED)
add_library(mnav_baselines SHARED
  src/register.cpp
  src/straight.cpp
  src/orca_lp.cpp
  src/orca_constraints.cpp
  src/neighbors.cpp
  src/orca_engine.cpp
  src/orca.cpp
  src/nh_orca.cpp)
mnav_module(baselines)
target_link_libraries(mnav_baselines PUBLIC mnav_core PRIVATE NLopt::nlopt)
