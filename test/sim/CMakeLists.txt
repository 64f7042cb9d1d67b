add_executable(test_sim test_scenario.cpp test_world.cpp)
target_link_libraries(test_sim PRIVATE glint_sim GTest::gtest_main)
# The tests load the shipped scenario files from the source tree.
target_compile_definitions(test_sim PRIVATE GLINT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(test_sim)
