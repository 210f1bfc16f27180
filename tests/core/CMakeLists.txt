mnav_add_test(test_core
  SOURCES test_geometry.cpp test_scene.cpp test_scenario.cpp test_training_families.cpp test_run.cpp test_roadmap.cpp test_live.cpp test_manifest.cpp test_neighbors.cpp test_hash.cpp test_render_size.cpp
  LIBS mnav_core mnav_render mnav_baselines mnav_sensors mnav_maps)
# The template plugin is built with the command-line tests (tests/apps, only
# when the tool is built): the test that loads it is compiled only then.
if(TARGET mnav)
  target_compile_definitions(test_core PRIVATE MNAV_HAVE_TEMPLATE_PLUGIN=1)
endif()
# The manifest tests load the built-in modules and the template plugin.
foreach(t mnav_plugin_baselines mnav_plugin_maps mnav_plugin_sensors mnav_template_seek)
  if(TARGET ${t})
    add_dependencies(test_core ${t})
  endif()
endforeach()
