# The message set: a round trip of every type in Release.
add_executable(test_lcmtypes test_messages.cpp)
target_link_libraries(test_lcmtypes PRIVATE glint_lcmtypes GTest::gtest_main)
gtest_discover_tests(test_lcmtypes DISCOVERY_TIMEOUT 30)
