add_executable(test_sim test_scenario.cpp test_world.cpp test_command_authority.cpp test_ranging_schedule.cpp
               test_emulated_fleet.cpp test_emulated_linktrack.cpp)
target_link_libraries(test_sim PRIVATE glint_sim glint_sim_autopilot glint_sim_uwb glint_sanity_messages GTest::gtest_main)
# The tests load the shipped scenario files from the source tree.
target_compile_definitions(test_sim PRIVATE GLINT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(test_sim)

# The rendered UV camera (sim/camera_renderer): physics, determinism, and what the detector
# (vision/detector) finds on rendered frames.
add_executable(test_render test_camera_renderer.cpp test_render_detection.cpp)
target_link_libraries(test_render PRIVATE glint_sim glint_vision GTest::gtest_main)
target_compile_definitions(test_render PRIVATE GLINT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(test_render TEST_PREFIX "render." DISCOVERY_TIMEOUT 60)

# The simulated camera source (sim/simulated_camera) through the agent's detector front end and
# its process, as glint-sim-agent runs them.
add_executable(test_sim_camera test_simulated_camera.cpp test_camera_capture.cpp)
target_link_libraries(test_sim_camera PRIVATE glint_sim_camera glint_camera_driver GTest::gtest_main)
target_compile_definitions(test_sim_camera PRIVATE GLINT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(test_sim_camera TEST_PREFIX "sim_camera." DISCOVERY_TIMEOUT 60)

if(GLINT_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  add_executable(bench_render bench_render.cpp)
  target_link_libraries(bench_render PRIVATE glint_sim glint_vision benchmark::benchmark)
  target_compile_definitions(bench_render PRIVATE GLINT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()

# glint-sim-agent (and glint-agent handed a scenario) as processes over udpm, inside a private
# network namespace.
add_executable(test_sim_agent_process test_sim_agent_process.cpp)
target_link_libraries(test_sim_agent_process PRIVATE glint_sim_camera GTest::gtest_main)
target_compile_definitions(test_sim_agent_process PRIVATE GLINT_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                           GLINT_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}")
add_dependencies(test_sim_agent_process glint-sim-agent glint-agent)
gtest_discover_tests(test_sim_agent_process TEST_PREFIX "sim_camera." DISCOVERY_TIMEOUT 30
                     PROPERTIES TIMEOUT 60 LABELS multiprocess)

# glint-sim behind emulated autopilots (the mavlink scenario) as a process, this test as a
# bridge on one aircraft's UDP port, inside a private network namespace.
add_executable(test_sim_autopilot_process test_sim_autopilot_process.cpp)
target_link_libraries(test_sim_autopilot_process PRIVATE glint_runtime glint_autopilot GTest::gtest_main)
target_compile_definitions(test_sim_autopilot_process PRIVATE GLINT_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}")
add_dependencies(test_sim_autopilot_process glint-sim)
gtest_discover_tests(test_sim_autopilot_process TEST_PREFIX "sim_autopilot." DISCOVERY_TIMEOUT 30
                     PROPERTIES TIMEOUT 60 LABELS multiprocess)

# The simulated camera's lossless capture as processes: glint-sim + glint-sim-agent
# --camera-capture, then glint-camera --frames --detect on the capture (and on its H.264
# re-encoding), inside a private network namespace.
add_executable(test_camera_capture_process test_camera_capture_process.cpp)
target_link_libraries(test_camera_capture_process PRIVATE glint_sim_camera glint_camera_driver GTest::gtest_main)
target_compile_definitions(test_camera_capture_process PRIVATE GLINT_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                           GLINT_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}")
add_dependencies(test_camera_capture_process glint-sim glint-sim-agent glint-camera)
gtest_discover_tests(test_camera_capture_process TEST_PREFIX "sim_camera." DISCOVERY_TIMEOUT 30
                     PROPERTIES TIMEOUT 120 LABELS multiprocess)

# The simulator's events and their messages (sim/events.hpp, sim/messages.hpp), header-only.
add_executable(test_sim_messages test_events.cpp test_messages.cpp)
target_link_libraries(test_sim_messages PRIVATE glint_sim glint_sanity_messages GTest::gtest_main)
gtest_discover_tests(test_sim_messages DISCOVERY_TIMEOUT 30)
