# The estimator node's camera path without a bus (rendered blobs -> REL_POSE reflection and
# marker-baseline sources), plus the paired test of the evaluation.
add_executable(test_wiring test_camera_wiring.cpp)
target_link_libraries(test_wiring PRIVATE glint_sim_camera glint_estimator_node glint_eval GTest::gtest_main)
target_compile_definitions(test_wiring PRIVATE GLINT_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}/../..")
gtest_discover_tests(test_wiring TEST_PREFIX "wiring." DISCOVERY_TIMEOUT 60)
