# The `mnav` command-line tool.
file(READ ${PROJECT_SOURCE_DIR}/scenarios/default.yaml MNAV_DEFAULT_SCENARIO)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/scenarios/default.yaml)
configure_file(mnav/default_scenario.hpp.in ${CMAKE_CURRENT_BINARY_DIR}/gen/default_scenario.hpp @ONLY)

add_executable(mnav
  mnav/main.cpp
  mnav/cli.cpp
  mnav/cmd_run.cpp
  mnav/cmd_bench.cpp
  mnav/help.cpp
  mnav/cmd_info.cpp
  mnav/cmd_observe.cpp
  mnav/cmd_saliency.cpp
  mnav/cmd_train.cpp
  mnav/video.cpp)
target_include_directories(mnav PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/gen ${CMAKE_CURRENT_SOURCE_DIR}/mnav)
target_compile_options(mnav PRIVATE ${MNAV_WARNINGS} ${MNAV_FP_FLAGS})
target_link_libraries(mnav PRIVATE mnav_core mnav_baselines PkgConfig::CAIRO nlohmann_json::nlohmann_json)
foreach(lib mnav_sensors mnav_maps mnav_policies)
  if(TARGET ${lib})
    target_link_libraries(mnav PRIVATE ${lib})
  endif()
endforeach()
# Without the policies module (MNAV_SKIP_MODULES=policies) the tool has no
# learned policies and `mnav train` says so.
if(TARGET mnav_policies)
  target_compile_definitions(mnav PRIVATE MNAV_HAVE_POLICIES=1)
endif()
set_target_properties(mnav PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
install(TARGETS mnav RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
