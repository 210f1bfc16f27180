cmake_minimum_required(VERSION 3.21)
project(mnav VERSION 0.2.0 LANGUAGES C CXX
        DESCRIPTION "Multi-robot navigation: DeepMNavigate, local DRL, ORCA, NH-ORCA")

# Options exist only for the top-level build, so an embedding project is not
# flooded with ours (RVO2, Box2D habit).
if(PROJECT_IS_TOP_LEVEL)
  option(MNAV_BUILD_TESTS "Build the test suite" ON)
  option(MNAV_BUILD_BENCHMARKS "Build the Google Benchmark programs" ON)
  option(MNAV_BUILD_APPS "Build the mnav command-line tool" ON)
  option(MNAV_BUILD_PYTHON "Build the Python package (needs pybind11-dev, python3-dev)" ON)
  option(MNAV_WITH_MPI "Use Open MPI when found: mpirun -np N mnav bench/compare/train (libopenmpi-dev)" ON)
  # ./dev test --sanitize: AddressSanitizer + UndefinedBehaviorSanitizer over
  # everything built here (docs/reliability.md). "thread" for ThreadSanitizer.
  set(MNAV_SANITIZE "" CACHE STRING "Sanitizers for the whole build: '', 'address,undefined' or 'thread'")
  if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
    set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
  endif()
  find_program(MNAV_CCACHE ccache)
  if(MNAV_CCACHE)
    set(CMAKE_CXX_COMPILER_LAUNCHER ${MNAV_CCACHE})
  endif()
else()
  set(MNAV_BUILD_TESTS OFF)
  set(MNAV_BUILD_BENCHMARKS OFF)
  set(MNAV_BUILD_APPS OFF)
  set(MNAV_BUILD_PYTHON OFF)
endif()

if(MNAV_SANITIZE)
  add_compile_options(-fsanitize=${MNAV_SANITIZE} -fno-omit-frame-pointer)
  if(MNAV_SANITIZE MATCHES "undefined")
    add_compile_options(-fno-sanitize-recover=undefined)
  endif()
  add_link_options(-fsanitize=${MNAV_SANITIZE})
endif()

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
# Hidden by default: only what carries MNAV_*_API is exported.
set(CMAKE_CXX_VISIBILITY_PRESET hidden)
set(CMAKE_VISIBILITY_INLINES_HIDDEN ON)

include(GNUInstallDirs)
include(GenerateExportHeader)
include(CMakePackageConfigHelpers)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/lib)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
set(CMAKE_INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}")
# The build tree has the install's layout (bin/, lib/, lib/mnav/plugins/,
# libexec/mnav/), so it is linked with the install RPATH itself. A separate
# build RPATH would be padded with ':' to the install RPATH's length for
# the rewrite at install, and the loader reads each empty entry as the
# current directory (a hundred failed opens at every start).
set(CMAKE_BUILD_WITH_INSTALL_RPATH ON)

# Same seed, same binary -> same bits: no contraction of a*b+c into FMA,
# never -ffast-math.
set(MNAV_WARNINGS -Wall -Wextra -Wpedantic -Wshadow=local -Wno-unused-parameter)
set(MNAV_FP_FLAGS -ffp-contract=off -fno-fast-math)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(fcl REQUIRED)
find_package(CGAL REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(CAIRO REQUIRED IMPORTED_TARGET cairo)
find_package(Threads REQUIRED)
if(MNAV_WITH_MPI)
  find_package(MPI COMPONENTS C)
  find_program(MNAV_MPIRUN NAMES mpirun mpiexec)
endif()

include(cmake/MnavPlugin.cmake)
# The plugin ABI version, read from its one definition (plugin_loader.hpp),
# for the package configuration (mnav_PLUGIN_ABI_VERSION).
file(STRINGS ${PROJECT_SOURCE_DIR}/core/include/mnav/core/plugin_loader.hpp MNAV_ABI_LINE
     REGEX "kPluginAbiVersion = [0-9]+")
string(REGEX REPLACE ".*kPluginAbiVersion = ([0-9]+).*" "\\1" MNAV_PLUGIN_ABI_VERSION "${MNAV_ABI_LINE}")
if(NOT MNAV_PLUGIN_ABI_VERSION MATCHES "^[0-9]+$")
  message(FATAL_ERROR "cannot read kPluginAbiVersion from core/include/mnav/core/plugin_loader.hpp")
endif()

# mnav_module(<name>): the install and export boilerplate every module shares.
# Headers live in <module>/include/mnav/<module>/, the generated export header
# in the build tree's include/mnav/<module>/export.hpp.
function(mnav_module name)
  set(target mnav_${name})
  add_library(mnav::${name} ALIAS ${target})
  string(TOUPPER ${name} upper)
  generate_export_header(${target}
    BASE_NAME MNAV_${upper}
    EXPORT_MACRO_NAME MNAV_${upper}_API
    EXPORT_FILE_NAME ${PROJECT_BINARY_DIR}/include/mnav/${name}/export.hpp)
  target_include_directories(${target} PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
    $<BUILD_INTERFACE:${PROJECT_BINARY_DIR}/include>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_compile_options(${target} PRIVATE ${MNAV_WARNINGS} ${MNAV_FP_FLAGS})
  set_target_properties(${target} PROPERTIES
    VERSION ${PROJECT_VERSION}
    SOVERSION ${PROJECT_VERSION_MAJOR}.${PROJECT_VERSION_MINOR}
    EXPORT_NAME ${name})
  install(TARGETS ${target} EXPORT mnavTargets
    LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
    ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
    RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  install(DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
  install(FILES ${PROJECT_BINARY_DIR}/include/mnav/${name}/export.hpp
          DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/mnav/${name})
endfunction()

# Modules, in dependency order (core <- render, sensors, maps <- baselines, policies <- apps).
# Each installs its own headers and joins the mnavTargets export set.
set(MNAV_SKIP_MODULES "" CACHE STRING "Modules not to build (developer use, e.g. sensors;maps)")
foreach(module core render sensors maps baselines policies)
  if(EXISTS ${PROJECT_SOURCE_DIR}/${module}/CMakeLists.txt AND NOT module IN_LIST MNAV_SKIP_MODULES)
    add_subdirectory(${module})
  endif()
endforeach()

# The tool needs the sensors, maps and baselines (observe, the defaults)
# and the renderer (opened on demand); the learned policies are optional in it.
if(MNAV_BUILD_APPS AND TARGET mnav_render AND TARGET mnav_sensors AND TARGET mnav_maps AND TARGET mnav_baselines)
  add_subdirectory(apps)
elseif(MNAV_BUILD_APPS)
  message(STATUS "mnav: the mnav tool is not built (MNAV_SKIP_MODULES leaves out a module it needs)")
endif()
# The built-in policy families as plugin modules (after apps/: their
# manifests are written by the mnav tool).
add_subdirectory(plugins/builtin)
if(MNAV_BUILD_PYTHON AND TARGET mnav_policies AND TARGET mnav_baselines AND TARGET mnav_render)
  add_subdirectory(python)
endif()
if(MNAV_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
  if(TARGET mnav_policies_objects AND TARGET mnav_template_seek)
    add_subdirectory(fuzz)
  endif()
endif()
if(MNAV_BUILD_BENCHMARKS)
  add_subdirectory(benchmarks)
endif()

# ---- install: headers, targets, package config --------------------------------
install(DIRECTORY plugins/include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT mnavTargets NAMESPACE mnav::
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/mnav)
configure_package_config_file(cmake/mnavConfig.cmake.in
        ${PROJECT_BINARY_DIR}/mnavConfig.cmake
        INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/mnav)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/mnavConfigVersion.cmake
        COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/mnavConfig.cmake
              ${PROJECT_BINARY_DIR}/mnavConfigVersion.cmake
              cmake/MnavPlugin.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/mnav)
