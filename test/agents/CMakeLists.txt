# The agent library (glint_agent) on its own, without the simulator: the detector front end, the
# onboard camera source and the agent process over a memq:// bus.
add_executable(test_agent test_detector_front_end.cpp test_onboard_camera.cpp test_agent_process.cpp
  test_agent_sanity.cpp)
target_link_libraries(test_agent PRIVATE glint_agent GTest::gtest_main)
target_compile_definitions(test_agent PRIVATE GLINT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(test_agent TEST_PREFIX "agent." DISCOVERY_TIMEOUT 30)

# The onboard agent must build without the simulator: neither glint_agent nor glint-agent may
# link glint_sim (checked on the generated link line, so a stray dependency fails the tests).
add_test(NAME agent.OnboardAgentLinksNoSimulator
         COMMAND ${CMAKE_COMMAND} -DLINK_TXT=${CMAKE_BINARY_DIR}/agents/CMakeFiles/glint-agent.dir/link.txt
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/check_no_sim.cmake)

# The agents' side of the UWB pipeline: AgentStateBuilder (the 10 Hz state broadcasts).
add_executable(test_agents test_pipeline.cpp)
target_link_libraries(test_agents PRIVATE glint_agent GTest::gtest_main)
gtest_discover_tests(test_agents DISCOVERY_TIMEOUT 30)

# The camera driver (glint-camera) on lossless video files written here (FFV1/HFYU/MPNG).
add_executable(test_camera_driver test_camera_driver.cpp)
target_link_libraries(test_camera_driver PRIVATE glint_camera_driver GTest::gtest_main)
target_compile_definitions(test_camera_driver PRIVATE GLINT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(test_camera_driver TEST_PREFIX "agent." DISCOVERY_TIMEOUT 30)
add_test(NAME agent.CameraDriverLinksNoSimulator
         COMMAND ${CMAKE_COMMAND} -DLINK_TXT=${CMAKE_BINARY_DIR}/agents/CMakeFiles/glint-camera.dir/link.txt
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/check_no_sim.cmake)

if(GLINT_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  add_executable(bench_camera_driver bench_camera_driver.cpp)
  target_link_libraries(bench_camera_driver PRIVATE glint_camera_driver benchmark::benchmark)
  target_compile_definitions(bench_camera_driver PRIVATE GLINT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()

# The camera source's odometry history (height and attitude at an exposure) and the blob
# publication, one file each, on the agent library alone.
add_executable(test_agent_units test_camera_source.cpp test_blob_publishing.cpp)
target_link_libraries(test_agent_units PRIVATE glint_agent GTest::gtest_main)
gtest_discover_tests(test_agent_units TEST_PREFIX "agent." DISCOVERY_TIMEOUT 30)
