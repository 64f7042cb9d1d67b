# The time gate, the bounds table, the carried ranges and the device clock mapper (sanity/), on their own.
add_executable(test_sanity test_time_gate.cpp test_message_checks.cpp test_clock_mapper.cpp test_carried_range.cpp)
target_link_libraries(test_sanity PRIVATE glint_sanity_messages GTest::gtest_main)
gtest_discover_tests(test_sanity TEST_PREFIX "sanity." DISCOVERY_TIMEOUT 30)

# The bounds table itself (sanity/bounds.hpp).
add_executable(test_bounds test_bounds.cpp)
target_link_libraries(test_bounds PRIVATE glint_sanity GTest::gtest_main)
gtest_discover_tests(test_bounds TEST_PREFIX "sanity." DISCOVERY_TIMEOUT 30)
