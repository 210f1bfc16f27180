# The Python package `mnav` (docs/python.md): the extension
# module _mnav (pybind11) and the pure-Python modules beside it, laid out in
# the build tree as an importable package (PYTHONPATH=build/python) and
# installed into <prefix>/lib/python3.X/site-packages/mnav.
#
# The interpreter: MNAV_PYTHON, by default Debian's /usr/bin/python3 when it
# exists (the one python3-numpy, python3-torch and python3-pytest belong to;
# a python3 earlier on PATH, such as a pyenv one, has none of them).
#
# Under `pip install .` (scikit-build-core, SKBUILD set) the interpreter is
# the one pip runs for, and the package is the install's top level.
if(SKBUILD)
  set(MNAV_PYTHON ${Python_EXECUTABLE})
elseif(NOT DEFINED MNAV_PYTHON)
  if(EXISTS /usr/bin/python3)
    set(MNAV_PYTHON /usr/bin/python3 CACHE FILEPATH "Python interpreter the mnav package is built for")
  else()
    find_program(MNAV_PYTHON_FOUND python3 REQUIRED)
    set(MNAV_PYTHON ${MNAV_PYTHON_FOUND} CACHE FILEPATH "Python interpreter the mnav package is built for")
  endif()
endif()
set(Python_EXECUTABLE ${MNAV_PYTHON})
find_package(Python 3.9 COMPONENTS Interpreter Development.Module)
find_package(pybind11 2.6 CONFIG QUIET)
if(NOT Python_FOUND OR NOT pybind11_FOUND)
  message(WARNING "mnav: the Python package is not built: needs ${MNAV_PYTHON} with its headers and pybind11 "
                  "(apt-get install python3-dev pybind11-dev; ./dev setup installs them)")
  return()
endif()

set(MNAV_PY_DIR ${PROJECT_BINARY_DIR}/python/mnav)
pybind11_add_module(mnav_python MODULE NO_EXTRAS src/module.cpp src/bind_scenario.cpp src/bind_scene.cpp src/bind_env.cpp src/bind_simulation.cpp src/bind_policy.cpp)
set_target_properties(mnav_python PROPERTIES
  OUTPUT_NAME _mnav
  LIBRARY_OUTPUT_DIRECTORY ${MNAV_PY_DIR}
  # site-packages/mnav/_mnav.so -> lib/ when installed (the first entry);
  # build/python/mnav/ -> build/lib/ in the build tree (the second), the one
  # place whose layout is not the install's. Linked with it as it is (the
  # build tree uses the install RPATH: see the top CMakeLists.txt).
  INSTALL_RPATH "$ORIGIN/../../..:$ORIGIN/../../lib")
if(SKBUILD)
  # site-packages/mnav/_mnav.so -> site-packages/mnav/lib/ (the wheel's
  # prefix is the package itself).
  set_target_properties(mnav_python PROPERTIES INSTALL_RPATH "$ORIGIN/lib")
endif()
target_link_libraries(mnav_python PRIVATE mnav_core mnav_render mnav_sensors mnav_maps mnav_baselines mnav_policies)
target_compile_options(mnav_python PRIVATE ${MNAV_WARNINGS} ${MNAV_FP_FLAGS})

# The pure-Python part, copied beside the extension (a change re-copies it).
set(MNAV_PY_SOURCES __init__.py __main__.py env.py gym_env.py bench.py nets.py policy.py py.typed _mnav.pyi)
foreach(f ${MNAV_PY_SOURCES})
  configure_file(${CMAKE_CURRENT_SOURCE_DIR}/mnav/${f} ${MNAV_PY_DIR}/${f} COPYONLY)
endforeach()

set(MNAV_PYTHON_INSTALL_DIR
    ${CMAKE_INSTALL_LIBDIR}/python${Python_VERSION_MAJOR}.${Python_VERSION_MINOR}/site-packages
    CACHE STRING "Where `cmake --install` puts the mnav package, relative to the prefix")
# Under pip the install's prefix is site-packages/mnav itself.
if(SKBUILD)
  set(MNAV_PY_PACKAGE_DIR .)
else()
  set(MNAV_PY_PACKAGE_DIR ${MNAV_PYTHON_INSTALL_DIR}/mnav)
endif()
install(TARGETS mnav_python LIBRARY DESTINATION ${MNAV_PY_PACKAGE_DIR})
list(TRANSFORM MNAV_PY_SOURCES PREPEND ${CMAKE_CURRENT_SOURCE_DIR}/mnav/)
install(FILES ${MNAV_PY_SOURCES} DESTINATION ${MNAV_PY_PACKAGE_DIR})
