# A policy plugin built out of tree against an installed mnav:
#
#   cmake -S plugins/template -B build-plugin -DCMAKE_PREFIX_PATH=/where/mnav/is
#   cmake --build build-plugin
#   MNAV_PLUGIN_PATH=build-plugin mnav run scene.yaml --policy template-seek
cmake_minimum_required(VERSION 3.21)
project(mnav_template_plugin LANGUAGES CXX)

find_package(mnav 0.2 REQUIRED)

# mnav_add_plugin comes with the package: a MODULE library linked to mnav::core.
mnav_add_plugin(mnav_template_seek SOURCES template_seek.cpp)
# A map-encoder plugin (template-occupancy), used by a learned policy
# trained with it: MNAV_PLUGIN_PATH=build-plugin mnav observe scene.yaml --map template-occupancy ...
mnav_add_plugin(mnav_template_occupancy SOURCES template_occupancy.cpp)
