find_package(GTest REQUIRED)
add_executable(mnav_tests
  test_geometry.cpp
  test_scene.cpp)
target_link_libraries(mnav_tests PRIVATE mnav_core mnav_baselines GTest::gtest GTest::gtest_main)
target_compile_options(mnav_tests PRIVATE ${MNAV_WARNINGS})
include(GoogleTest)
gtest_discover_tests(mnav_tests)
