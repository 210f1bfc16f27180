# Google Benchmark programs, one file per subject. Results go to BENCHMARKS.md.
find_package(benchmark REQUIRED)
# bench_map_cnn links the policies module's objects, whose usage requirements
# name libtorch's imported targets: they must be visible in this directory.
if(TARGET mnav_policies_objects)
  find_package(Torch REQUIRED)
endif()
file(GLOB MNAV_BENCH_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/bench_*.cpp)
foreach(src ${MNAV_BENCH_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_compile_options(${name} PRIVATE ${MNAV_FP_FLAGS})
  # Every module that exists, so a benchmark may use any of them.
  foreach(lib mnav_core mnav_sensors mnav_maps mnav_baselines mnav_policies)
    if(TARGET ${lib} AND NOT (name STREQUAL "bench_map_cnn" AND lib STREQUAL "mnav_policies"))
      target_link_libraries(${name} PRIVATE ${lib})
    endif()
  endforeach()
  # bench_map_cnn times the policies module's private map branch: it links
  # the module's objects (like the tests) instead of the shared library.
  if(name STREQUAL "bench_map_cnn")
    if(TARGET mnav_policies_objects)
      target_sources(${name} PRIVATE $<TARGET_OBJECTS:mnav_policies_objects>)
      target_link_libraries(${name} PRIVATE mnav_policies_objects)
      target_compile_options(${name} PRIVATE -Wno-pedantic -Wno-shadow=local)
    else()
      set_target_properties(${name} PROPERTIES EXCLUDE_FROM_ALL ON)
    endif()
  endif()
  target_link_libraries(${name} PRIVATE benchmark::benchmark)
endforeach()
