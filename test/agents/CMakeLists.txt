add_executable(test_agents test_pipeline.cpp)
target_link_libraries(test_agents PRIVATE glint_camera_front_end glint_estimator_node glint_sim GTest::gtest_main)
gtest_discover_tests(test_agents DISCOVERY_TIMEOUT 30)

# Time per SwarmEstimator::estimates() call, pairwise vs joint (not a ctest test).
if(GLINT_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  add_executable(bench_swarm bench_swarm.cpp)
  target_link_libraries(bench_swarm PRIVATE glint_camera_front_end glint_estimator glint_sim benchmark::benchmark)
endif()
