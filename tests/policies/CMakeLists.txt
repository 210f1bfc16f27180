# Learned policies: network shapes, weights files, the plugins, training
# (resume, learning). Uses the module's private headers (libtorch inside).
find_package(Torch REQUIRED)
mnav_add_test(test_policies
  SOURCES test_networks.cpp test_map_cnn.cpp test_training.cpp test_shipped.cpp test_guard.cpp test_guide.cpp test_learned_statistical.cpp test_concurrency.cpp test_observer.cpp test_environment.cpp test_saliency.cpp $<TARGET_OBJECTS:mnav_policies_objects>
  LIBS mnav_policies_objects mnav_baselines)
target_compile_options(test_policies PRIVATE -Wno-pedantic -Wno-shadow=local)
target_compile_definitions(test_policies PRIVATE MNAV_TEST_DIR="${CMAKE_CURRENT_SOURCE_DIR}"
  MNAV_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# SIGKILL in the middle of training, then --resume: same final weights as an
# uninterrupted run.
add_test(NAME train_kill_resume
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/kill_resume.sh $<TARGET_FILE:mnav> ${PROJECT_SOURCE_DIR}/configs/train/smoke.yaml)
set_tests_properties(train_kill_resume PROPERTIES LABELS "training" TIMEOUT 600)
