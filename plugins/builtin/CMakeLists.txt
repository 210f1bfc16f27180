# mnav's own families (policies, map encoders, the laser) as plugin modules, built like a third-party
# plugin (mnav_add_plugin) into lib/mnav/plugins/ (installed to
# <libdir>/mnav/plugins), each with its manifest (NAME.manifest.json,
# written by `mnav plugins --write-manifest` after the module is linked).
# The mnav tool declares their entries from the manifests and opens a
# module when one of its entries is first used (docs/plugins.md).
# Beside the core library: build/lib (CMAKE_LIBRARY_OUTPUT_DIRECTORY) here,
# <libdir> in an install.
set(MNAV_BUILTIN_DIR ${PROJECT_BINARY_DIR}/lib/mnav/plugins)

function(mnav_builtin_module name library)
  set(target mnav_plugin_${name})
  mnav_add_plugin(${target} SOURCES ${name}.cpp LINKS ${library})
  target_compile_options(${target} PRIVATE ${MNAV_WARNINGS})
  set_target_properties(${target} PROPERTIES
    OUTPUT_NAME ${name}
    LIBRARY_OUTPUT_DIRECTORY ${MNAV_BUILTIN_DIR}
    INSTALL_RPATH "$ORIGIN/../..")
  if(TARGET mnav)
    # The manifest, from the module's own registration. Leak checking is
    # off for this build step (libtorch's allocations live to exit).
    add_dependencies(${target} mnav)
    add_custom_command(TARGET ${target} POST_BUILD
      COMMAND ${CMAKE_COMMAND} -E env ASAN_OPTIONS=detect_leaks=0
              $<TARGET_FILE:mnav> plugins --write-manifest $<TARGET_FILE:${target}>
      VERBATIM)
    install(FILES ${MNAV_BUILTIN_DIR}/${name}.manifest.json DESTINATION ${CMAKE_INSTALL_LIBDIR}/mnav/plugins)
  endif()
  install(TARGETS ${target} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}/mnav/plugins)
endfunction()

# Module name and the library it registers, for each module that is built
# (MNAV_SKIP_MODULES may leave one out).
foreach(pair maps:mnav_maps sensors:mnav_sensors baselines:mnav_baselines learned:mnav_policies)
  string(REPLACE ":" ";" pair ${pair})
  list(GET pair 0 name)
  list(GET pair 1 library)
  if(TARGET ${library})
    mnav_builtin_module(${name} ${library})
  endif()
endforeach()
