# mnav::maps — motion-information map encoders (global map, local map).
# CGAL's exact predicates are used in src/raster_cgal.cpp only.
add_library(mnav_maps SHARED
  src/dense.cpp
  src/motion_map.cpp
  src/raster_cgal.cpp
  src/register.cpp)
mnav_module(maps)
target_link_libraries(mnav_maps PUBLIC mnav_core PRIVATE CGAL::CGAL)
