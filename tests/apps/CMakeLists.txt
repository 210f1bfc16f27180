# Command-line contract tests: bad input -> one line + exit 2 + nothing
# written; plugins loaded, refused and listed; the installed package used
# out of tree (template plugin and a find_package consumer).
foreach(fixture wrong_abi wrong_build no_entry throwing duplicate faulty static_throw)
  mnav_add_plugin(fixture_${fixture} SOURCES plugins/${fixture}.cpp)
  set_target_properties(fixture_${fixture} PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/fixtures)
endforeach()
# The template plugin, built in tree as well, for the loader tests.
mnav_add_plugin(mnav_template_seek SOURCES ${PROJECT_SOURCE_DIR}/plugins/template/template_seek.cpp)
set_target_properties(mnav_template_seek PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/good)
# The template map encoder, in a directory of its own (not on the contract
# test's plugin path): observed, trained with and run (map_plugin.sh).
mnav_add_plugin(mnav_template_occupancy SOURCES ${PROJECT_SOURCE_DIR}/plugins/template/template_occupancy.cpp)
set_target_properties(mnav_template_occupancy PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/mapplugin)

add_test(NAME cli_contract
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_contract.sh $<TARGET_FILE:mnav>
          ${CMAKE_CURRENT_BINARY_DIR}/fixtures ${CMAKE_CURRENT_BINARY_DIR}/good ${PROJECT_SOURCE_DIR})
# Under ASan (./dev test --sanitize) it takes 3-5x longer: the determinism
# check runs the learned policies many times.
set_tests_properties(cli_contract PROPERTIES LABELS "cli" TIMEOUT 1500)

add_test(NAME installed_package
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/installed_package.sh ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR})
set_tests_properties(installed_package PROPERTIES LABELS "plugin;export" TIMEOUT 900)
if(MNAV_PYTHON)
  set_tests_properties(installed_package PROPERTIES ENVIRONMENT "MNAV_PYTHON=${MNAV_PYTHON}")
endif()

# The core and the light tool need no cairo: neither
# libmnav_core nor bin/mnav has libcairo among the libraries it loads
# (ldd: the whole tree of DT_NEEDED), while libmnav_render does.
add_test(NAME core_without_cairo
  COMMAND bash -c "set -e; for f in \"$1\" \"$2\"; do if ldd \"$f\" | grep -q libcairo; then echo \"$f needs cairo\"; exit 1; fi; done; ldd \"$3\" | grep -q libcairo || { echo \"$3 does not link cairo\"; exit 1; }; echo OK"
          _ $<TARGET_FILE:mnav_core> $<TARGET_FILE:mnav> $<TARGET_FILE:mnav_render>)
set_tests_properties(core_without_cairo PROPERTIES LABELS "export")

# The build tree is linked with the install RPATH: no empty RUNPATH entry
# (the current directory), nothing but $ORIGIN-relative entries.
add_test(NAME runpath COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/runpath.sh ${PROJECT_BINARY_DIR})
set_tests_properties(runpath PROPERTIES LABELS "export")

# Signals and failed encodes leave nothing behind (docs/reliability.md).
add_test(NAME check_command COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/check.sh $<TARGET_FILE:mnav>)
set_tests_properties(check_command PROPERTIES LABELS "cli" TIMEOUT 300)
add_test(NAME provenance COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/provenance.sh $<TARGET_FILE:mnav>)
set_tests_properties(provenance PROPERTIES LABELS "cli" TIMEOUT 600)
add_test(NAME interrupt COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/interrupt.sh $<TARGET_FILE:mnav>)
set_tests_properties(interrupt PROPERTIES LABELS "cli" TIMEOUT 600)

# The replay page: the file (self-contained, size, determinism,
# bench's index.html) and the page in headless Chromium (./dev setup
# installs it; missing, the test fails unless MNAV_SKIP_BROWSER_TESTS=1).
add_test(NAME replay_page COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/replay_page.sh $<TARGET_FILE:mnav>)
set_tests_properties(replay_page PROPERTIES LABELS "cli;replay" TIMEOUT 600)
if(DEFINED MNAV_PYTHON)
  set(MNAV_REPLAY_PYTHON ${MNAV_PYTHON})
elseif(EXISTS /usr/bin/python3)
  set(MNAV_REPLAY_PYTHON /usr/bin/python3)  # Debian's, with numpy
else()
  find_program(MNAV_REPLAY_PYTHON python3)
endif()
add_test(NAME replay_browser
  COMMAND ${MNAV_REPLAY_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/replay_browser.py $<TARGET_FILE:mnav>
          ${CMAKE_CURRENT_BINARY_DIR}/replay_browser)
set_tests_properties(replay_browser PROPERTIES LABELS "cli;replay;browser" TIMEOUT 900 SKIP_RETURN_CODE 77)
# mnav saliency: refusals, outputs, the reported action
# against mnav run, determinism.
if(TARGET mnav_policies)
  add_test(NAME saliency_cli COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/saliency_cli.sh $<TARGET_FILE:mnav>)
  set_tests_properties(saliency_cli PROPERTIES LABELS "cli" TIMEOUT 600)
endif()

# A map-encoder plugin through observe, training, sidecars and runs.
if(TARGET mnav_policies)
  add_test(NAME map_plugin COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/map_plugin.sh $<TARGET_FILE:mnav>
                                   ${CMAKE_CURRENT_BINARY_DIR}/mapplugin)
  set_tests_properties(map_plugin PROPERTIES LABELS "cli;plugin" TIMEOUT 900)
endif()

# mpirun -np 2 and 3 mnav bench / compare against one process (docs/distributed.md).
if(MPI_C_FOUND AND MNAV_MPIRUN)
  add_test(NAME mpi COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/mpi.sh $<TARGET_FILE:mnav>)
  set_tests_properties(mpi PROPERTIES LABELS "cli;mpi" TIMEOUT 600 RUN_SERIAL TRUE)
  if(TARGET mnav_policies)
    add_test(NAME mpi_train COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/mpi_train.sh $<TARGET_FILE:mnav> ${PROJECT_SOURCE_DIR})
    set_tests_properties(mpi_train PROPERTIES LABELS "training;mpi" TIMEOUT 900 RUN_SERIAL TRUE
      ENVIRONMENT "PYTHON=$<IF:$<BOOL:${MNAV_PYTHON}>,${MNAV_PYTHON},/usr/bin/python3>")
  endif()
endif()
