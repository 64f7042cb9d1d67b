# glint's MAVLink codec against one that is not ours: node-mavlink, run as a child process through
# test/autopilot/node/mavlink_peer.mjs. Node and node_modules (scripts/setup) are needed at test
# time only; without them the tests skip, they never fail the build.
find_package(nlohmann_json 3 REQUIRED)  # imported targets are per directory
find_program(GLINT_NODE_EXECUTABLE node)
if(NOT GLINT_NODE_EXECUTABLE)
  set(GLINT_NODE_EXECUTABLE "")  # the tests skip and say why
endif()

add_executable(test_mavlink_conformance test_mavlink_conformance.cpp)
target_link_libraries(test_mavlink_conformance PRIVATE glint_mavlink nlohmann_json::nlohmann_json GTest::gtest_main)
target_compile_definitions(test_mavlink_conformance PRIVATE
  GLINT_MAVLINK_PEER_DIR="${PROJECT_SOURCE_DIR}/test/autopilot/node"
  GLINT_NODE_EXECUTABLE="${GLINT_NODE_EXECUTABLE}")
gtest_discover_tests(test_mavlink_conformance TEST_PREFIX "mavlink_conformance." PROPERTIES TIMEOUT 60)

# glint-mavlink end to end against a scripted fake PX4 written with node-mavlink
# (test/autopilot/node/fake_autopilot.mjs): UDP loopback to the autopilot, LCM udpm (ttl=0) to the
# test, inside the test's private network namespace (test/runtime/process_harness.hpp). Skips
# without node/node_modules or without root.
add_executable(test_bridge_peer test_bridge_peer.cpp)
target_link_libraries(test_bridge_peer PRIVATE glint_runtime glint_lcmtypes nlohmann_json::nlohmann_json GTest::gtest_main)
target_include_directories(test_bridge_peer PRIVATE ${PROJECT_SOURCE_DIR}/test/runtime)  # process_harness.hpp
target_compile_definitions(test_bridge_peer PRIVATE
  GLINT_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}"
  GLINT_MAVLINK_PEER_DIR="${PROJECT_SOURCE_DIR}/test/autopilot/node"
  GLINT_NODE_EXECUTABLE="${GLINT_NODE_EXECUTABLE}")
add_dependencies(test_bridge_peer glint-mavlink)
gtest_discover_tests(test_bridge_peer TEST_PREFIX "bridge_peer." DISCOVERY_TIMEOUT 30
  PROPERTIES TIMEOUT 30 LABELS multiprocess)
