# Fuzzing (docs/reliability.md): mnav_fuzz, one target per input format,
# with committed seed corpora. CTest replays each corpus and fuzzes each
# target briefly (seeded, so a CI run is reproducible); fuzz for longer
# with  build/bin/mnav_fuzz TARGET --corpus fuzz/corpus/TARGET --seconds 600 --seed N.
find_package(Torch REQUIRED)
add_executable(mnav_fuzz driver.cpp targets.cpp $<TARGET_OBJECTS:mnav_policies_objects>)
target_link_libraries(mnav_fuzz PRIVATE mnav_policies_objects mnav_baselines)
target_include_directories(mnav_fuzz PRIVATE ${PROJECT_SOURCE_DIR}/policies/src)
target_compile_options(mnav_fuzz PRIVATE ${MNAV_WARNINGS} ${MNAV_FP_FLAGS} -Wno-pedantic)
target_compile_definitions(mnav_fuzz PRIVATE
  MNAV_FUZZ_GOOD_PLUGIN="$<TARGET_FILE:mnav_template_seek>"
  MNAV_FUZZ_WRONG_ABI_PLUGIN="$<TARGET_FILE:fixture_wrong_abi>")

set(MNAV_FUZZ_SECONDS 10 CACHE STRING "Seconds of mutation per fuzz target in the test suite")
foreach(target scenario train_config sidecar resume_log plugin_path live_api)
  add_test(NAME fuzz_${target}
    COMMAND mnav_fuzz ${target} --corpus ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${target}
            --seconds ${MNAV_FUZZ_SECONDS} --seed 1 --crashes ${CMAKE_CURRENT_BINARY_DIR})
  set_tests_properties(fuzz_${target} PROPERTIES LABELS "fuzz" TIMEOUT 300)
endforeach()
