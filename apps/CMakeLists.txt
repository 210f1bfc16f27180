# The `mnav` command-line tool, and `mnav-learned`.
#
# mnav links the core, the maps and the laser only: the policy families are
# plugin modules (plugins/builtin/), declared from their manifests and opened
# on first use, so that `mnav plugins` or an ORCA run never loads libtorch;
# the renderer (mnav::render, cairo) is opened by the first picture drawn.
# mnav-learned is the same tool with every family linked and registered in
# process; mnav runs it for the commands that need the learned policies'
# code itself (`mnav train`).
file(READ ${PROJECT_SOURCE_DIR}/scenarios/default.yaml MNAV_DEFAULT_SCENARIO)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/scenarios/default.yaml)
configure_file(mnav/default_scenario.hpp.in ${CMAKE_CURRENT_BINARY_DIR}/gen/default_scenario.hpp @ONLY)
# The replay page's template (HTML, CSS and JS in one editable file).
file(READ ${CMAKE_CURRENT_SOURCE_DIR}/mnav/replay_template.html MNAV_REPLAY_TEMPLATE)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/mnav/replay_template.html)
configure_file(mnav/replay_template.hpp.in ${CMAKE_CURRENT_BINARY_DIR}/gen/replay_template.hpp @ONLY)

# The commands both tools share, compiled once.
add_library(mnav_app_common OBJECT
  mnav/cmd_run.cpp
  mnav/cmd_bench.cpp
  mnav/help.cpp
  mnav/cmd_check.cpp
  mnav/cmd_info.cpp
  mnav/cmd_observe.cpp
  mnav/renderer.cpp
  mnav/replay.cpp
  mnav/video.cpp
  mnav/distributed.cpp)
target_include_directories(mnav_app_common PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/gen ${CMAKE_CURRENT_SOURCE_DIR}/mnav)
target_compile_options(mnav_app_common PRIVATE ${MNAV_WARNINGS} ${MNAV_FP_FLAGS})
target_link_libraries(mnav_app_common PRIVATE mnav_core mnav_sensors mnav_maps)
# The renderer is opened on demand (mnav/renderer.cpp), not linked: only its
# headers, and the file name to open beside libmnav_core.
target_include_directories(mnav_app_common PRIVATE $<TARGET_PROPERTY:mnav_render,INTERFACE_INCLUDE_DIRECTORIES>)
target_compile_definitions(mnav_app_common PRIVATE MNAV_RENDER_SONAME="$<TARGET_SONAME_FILE_NAME:mnav_render>")
# Open MPI, optional (MNAV_WITH_MPI, found in the top CMakeLists.txt):
# mpirun -np N mnav bench / compare split their work over the ranks
# (docs/distributed.md).
if(MPI_C_FOUND)
  target_link_libraries(mnav_app_common PUBLIC MPI::MPI_C)
  target_compile_definitions(mnav_app_common PRIVATE MNAV_HAVE_MPI=1)
  message(STATUS "mnav: MPI ${MPI_C_VERSION} (mpirun -np N mnav bench/compare/train)")
else()
  message(STATUS "mnav: built without MPI: one process (apt-get install libopenmpi-dev for mpirun)")
endif()

# main.cpp, cli.cpp (the registries), cmd_train.cpp and replay_record.cpp
# (the learned policies' observations) differ between the two.
function(mnav_tool target full)
  add_executable(${target} mnav/main.cpp mnav/cli.cpp mnav/cmd_train.cpp mnav/replay_record.cpp
                 $<TARGET_OBJECTS:mnav_app_common>)
  target_include_directories(${target} PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/gen ${CMAKE_CURRENT_SOURCE_DIR}/mnav)
  target_compile_options(${target} PRIVATE ${MNAV_WARNINGS} ${MNAV_FP_FLAGS})
  target_compile_definitions(${target} PRIVATE MNAV_FULL_TOOL=${full})
  target_include_directories(${target} PRIVATE $<TARGET_PROPERTY:mnav_render,INTERFACE_INCLUDE_DIRECTORIES>)
  target_link_libraries(${target} PRIVATE mnav_core mnav_sensors mnav_maps ${CMAKE_DL_LIBS})
  if(MPI_C_FOUND)
    target_link_libraries(${target} PRIVATE MPI::MPI_C)
  endif()
  add_dependencies(${target} mnav_render)
  set_target_properties(${target} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
endfunction()

mnav_tool(mnav 0)
install(TARGETS mnav RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

mnav_tool(mnav-learned 1)
target_link_libraries(mnav-learned PRIVATE mnav_baselines)
# Without the policies module (MNAV_SKIP_MODULES=policies) the tools have no
# learned policies and `mnav train` says so.
if(TARGET mnav_policies)
  # mnav saliency: the learned policies' networks themselves.
  target_sources(mnav-learned PRIVATE mnav/cmd_saliency.cpp)
  target_link_libraries(mnav-learned PRIVATE mnav_policies nlohmann_json::nlohmann_json)
  target_compile_definitions(mnav-learned PRIVATE MNAV_HAVE_POLICIES=1)
endif()
# Where the install puts it (libexec/mnav/), in the build tree too: mnav
# finds it there, and its RPATH is the install's.
set_target_properties(mnav-learned PROPERTIES
  INSTALL_RPATH "$ORIGIN/../../${CMAKE_INSTALL_LIBDIR}"
  RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/${CMAKE_INSTALL_LIBEXECDIR}/mnav)
install(TARGETS mnav-learned RUNTIME DESTINATION ${CMAKE_INSTALL_LIBEXECDIR}/mnav)
