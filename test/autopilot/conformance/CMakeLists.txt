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
