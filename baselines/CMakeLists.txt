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
# GCC's SLP vectoriser packs a Vec2 that arrives in two registers by
# storing both halves and loading them as one: a store-forwarding stall per
# call of agent_half_plane, 15 % of an ORCA step of RVO2's circle. Off for
# this library; the results are the same either way (no reassociation).
target_compile_options(mnav_baselines PRIVATE -fno-tree-slp-vectorize)
# Calls between this library's own exported functions (the ORCA step calls
# agent_half_plane and the linear program once per neighbour) go straight to
# them, not through the PLT: nothing is meant to interpose them.
target_compile_options(mnav_baselines PRIVATE -fno-semantic-interposition)
