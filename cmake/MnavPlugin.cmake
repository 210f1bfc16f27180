# mnav_add_plugin(<target> SOURCES <src>... [LINKS <lib>...] [NO_MANIFEST])
#
# Builds a policy/map/sensor plugin as a MODULE library that mnav loads with
# --plugin FILE or from a directory on MNAV_PLUGIN_PATH. The plugin links the
# public mnav::core target; its one exported entry point comes from
# MNAV_PLUGIN(...) in <mnav/plugin/plugin.hpp>.
function(mnav_add_plugin target)
  cmake_parse_arguments(ARG "NO_MANIFEST" "" "SOURCES;LINKS" ${ARGN})
  add_library(${target} MODULE ${ARG_SOURCES})
  if(TARGET mnav::core)
    target_link_libraries(${target} PRIVATE mnav::core ${ARG_LINKS})
  else()
    target_link_libraries(${target} PRIVATE mnav_core ${ARG_LINKS})
  endif()
  # Same seed, same binary -> same bits: no a*b+c contracted into FMA in
  # the plugin either (mnav's own targets use the same flag).
  target_compile_options(${target} PRIVATE -ffp-contract=off)
  set_target_properties(${target} PROPERTIES
    PREFIX ""
    CXX_VISIBILITY_PRESET hidden
    VISIBILITY_INLINES_HIDDEN ON
    CXX_STANDARD 20
    CXX_STANDARD_REQUIRED ON)
  # Against an installed mnav, the manifest beside the module
  # (docs/plugins.md, "Manifests") is rewritten after every link, so it
  # never describes another build. (The loader also notices a stale one.)
  if(NOT ARG_NO_MANIFEST AND DEFINED mnav_EXECUTABLE AND EXISTS "${mnav_EXECUTABLE}")
    add_custom_command(TARGET ${target} POST_BUILD
      COMMAND "${mnav_EXECUTABLE}" plugins --write-manifest $<TARGET_FILE:${target}>
      COMMENT "Writing the manifest of ${target}"
      VERBATIM)
  endif()
endfunction()
