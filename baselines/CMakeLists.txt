# mnav::baselines — straight-to-goal, ORCA, NH-ORCA.
add_library(mnav_baselines SHARED
  src/register.cpp
  src/straight.cpp)
add_library(mnav::baselines ALIAS mnav_baselines)
generate_export_header(mnav_baselines
  BASE_NAME MNAV_BASELINES
  EXPORT_MACRO_NAME MNAV_BASELINES_API
  EXPORT_FILE_NAME ${PROJECT_BINARY_DIR}/include/mnav/baselines/export.hpp)
target_include_directories(mnav_baselines PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_options(mnav_baselines PRIVATE ${MNAV_WARNINGS} ${MNAV_FP_FLAGS})
target_link_libraries(mnav_baselines PUBLIC mnav_core)
set_target_properties(mnav_baselines PROPERTIES
  VERSION ${PROJECT_VERSION}
  SOVERSION ${PROJECT_VERSION_MAJOR}.${PROJECT_VERSION_MINOR}
  EXPORT_NAME baselines)
install(TARGETS mnav_baselines EXPORT mnavTargets
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
