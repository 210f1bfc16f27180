# mnav::render — every picture mnav draws (trajectory PNG and SVG, video
# frames, curve plots, the observe and saliency figures), drawn with cairo.
# The core does not link it: cairo and its X11/font stack are loaded only by
# what draws. The mnav tool opens it on demand through its table
# (mnav/render/table.hpp); embedders, the policies module (training curves)
# and the Python package link it.
add_library(mnav_render SHARED
  src/figures.cpp
  src/render_cairo.cpp
  src/table.cpp)
mnav_module(render)
target_link_libraries(mnav_render
  PUBLIC mnav_core
  PRIVATE PkgConfig::CAIRO)
