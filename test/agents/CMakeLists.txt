# The agents' side of the UWB pipeline: AgentStateBuilder (the 10 Hz state broadcasts).
add_executable(test_agents test_pipeline.cpp)
target_link_libraries(test_agents PRIVATE glint_camera_front_end GTest::gtest_main)
gtest_discover_tests(test_agents DISCOVERY_TIMEOUT 30)
