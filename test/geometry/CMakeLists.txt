# geometry/: rotations and angles, the Fresnel reflectance, the line-of-sight frame.
add_executable(test_geometry test_geometry.cpp)
target_link_libraries(test_geometry PRIVATE glint_geometry GTest::gtest_main)
gtest_discover_tests(test_geometry TEST_PREFIX "geometry." DISCOVERY_TIMEOUT 30)
