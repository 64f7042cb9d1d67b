# The MAVLink codec, the bridge's rules, the emulated autopilot; against node-mavlink (conformance/).
add_executable(test_mavlink test_mavlink_codec.cpp)
target_link_libraries(test_mavlink PRIVATE glint_mavlink GTest::gtest_main)
gtest_discover_tests(test_mavlink TEST_PREFIX "mavlink.")

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/conformance/CMakeLists.txt AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/conformance/test_mavlink_conformance.cpp)
  add_subdirectory(conformance)
endif()
