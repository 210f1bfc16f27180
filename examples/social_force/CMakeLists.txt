# A social-force policy plugin (Helbing & Molnar 1995) written against the
# plugin SDK alone (docs/plugins.md, "What the SDK gives you"). Build it out
# of tree against an installed mnav, then benchmark it beside the built-ins:
#
#   cmake -S examples/social_force -B build-sf -DCMAKE_PREFIX_PATH=/where/mnav/is
#   cmake --build build-sf
#   MNAV_PLUGIN_PATH=build-sf mnav bench --policies social-force,orca,nh-orca --families circle --agents 8
cmake_minimum_required(VERSION 3.21)
project(mnav_social_force LANGUAGES CXX)

find_package(mnav 0.2 REQUIRED)

mnav_add_plugin(mnav_social_force SOURCES social_force.cpp)
