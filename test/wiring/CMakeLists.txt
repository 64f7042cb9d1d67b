# The camera wiring without a bus: the agent's camera front end (render -> detect ->
# blob_observation_t) and the estimator node's camera path (blobs -> REL_POSE sources
# reflection / marker_baseline), plus the paired test in the evaluation.
add_executable(test_wiring test_camera_wiring.cpp)
target_link_libraries(test_wiring PRIVATE glint_camera_front_end glint_estimator_node glint_eval GTest::gtest_main)
target_compile_definitions(test_wiring PRIVATE GLINT_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}/../..")
gtest_discover_tests(test_wiring TEST_PREFIX "wiring." DISCOVERY_TIMEOUT 60)
