# The MAVLink codec, the bridge's rules, the emulated autopilot; against node-mavlink (conformance/).
add_executable(test_mavlink test_mavlink_codec.cpp)
target_link_libraries(test_mavlink PRIVATE glint_mavlink GTest::gtest_main)
gtest_discover_tests(test_mavlink TEST_PREFIX "mavlink.")

# The emulated autopilot the simulator stands behind: its rules, and its telemetry read back.
add_executable(test_emulated_autopilot test_emulated_autopilot.cpp)
target_link_libraries(test_emulated_autopilot PRIVATE glint_autopilot GTest::gtest_main)
gtest_discover_tests(test_emulated_autopilot TEST_PREFIX "emulated_autopilot.")

# The parser fuzzed: a million random and a million mutated frames.
add_executable(test_mavlink_fuzz test_mavlink_fuzz.cpp)
target_link_libraries(test_mavlink_fuzz PRIVATE glint_mavlink GTest::gtest_main)
gtest_discover_tests(test_mavlink_fuzz TEST_PREFIX "mavlink_fuzz.")

# The bridge's rules against a scripted autopilot, and the clock mapping.
add_executable(test_bridge test_bridge.cpp)
target_link_libraries(test_bridge PRIVATE glint_autopilot GTest::gtest_main)
gtest_discover_tests(test_bridge TEST_PREFIX "bridge.")

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/conformance/CMakeLists.txt AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/conformance/test_mavlink_conformance.cpp)
  add_subdirectory(conformance)
endif()

if(GLINT_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  # Decode + convert per message, beside the parser alone; a setpoint's encoding.
  add_executable(bench_mavlink bench_mavlink.cpp)
  target_link_libraries(bench_mavlink PRIVATE glint_autopilot benchmark::benchmark)
  # One glint-mavlink process's CPU at 50 Hz odometry (a vehicle on loopback UDP, a memq bus).
  add_executable(bench_bridge_cpu bench_bridge_cpu.cpp)
  target_link_libraries(bench_bridge_cpu PRIVATE glint_autopilot glint_runtime)
  target_compile_definitions(bench_bridge_cpu PRIVATE GLINT_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}")
  add_dependencies(bench_bridge_cpu glint-mavlink)
endif()

# The MAVLink message definitions (lengths, wire order, truncation, the id table) and the bridge's
# message conversions, one file each.
add_executable(test_mavlink_messages test_mavlink_messages.cpp)
target_link_libraries(test_mavlink_messages PRIVATE glint_mavlink GTest::gtest_main)
gtest_discover_tests(test_mavlink_messages TEST_PREFIX "mavlink.")
add_executable(test_bridge_messages test_bridge_messages.cpp)
target_link_libraries(test_bridge_messages PRIVATE glint_autopilot glint_lcmtypes GTest::gtest_main)
gtest_discover_tests(test_bridge_messages TEST_PREFIX "bridge.")

# glint-mavlink's object in this process (memq:// bus, loopback UDP to an emulated PX4): odometry
# out, commands flown, the heartbeat's counts; its key file, options and checked configuration.
add_executable(test_bridge_process test_bridge_process.cpp)
target_link_libraries(test_bridge_process PRIVATE glint_autopilot_process GTest::gtest_main)
gtest_discover_tests(test_bridge_process TEST_PREFIX "bridge." DISCOVERY_TIMEOUT 30 PROPERTIES TIMEOUT 60)
