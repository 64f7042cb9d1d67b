# Tests of the estimator library (trilateration, AML pose estimator, EKF baseline, CSV tools).
add_executable(glint_estimator_tests
  test_trilateration.cpp
  test_pose.cpp
  test_peer_vectors.cpp
  test_tools.cpp)
target_link_libraries(glint_estimator_tests PRIVATE glint_estimator glint_test_support GTest::gtest_main)
target_compile_definitions(glint_estimator_tests PRIVATE
  GLINT_TRILATERATE_EXE="$<TARGET_FILE:glint-trilaterate>"
  GLINT_POSE_EXE="$<TARGET_FILE:glint-pose>")
add_dependencies(glint_estimator_tests glint-trilaterate glint-pose)
gtest_discover_tests(glint_estimator_tests TEST_PREFIX "estimator." DISCOVERY_TIMEOUT 60)

if(GLINT_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  add_executable(glint_bench_estimator bench_estimator.cpp)
  target_link_libraries(glint_bench_estimator PRIVATE glint_estimator benchmark::benchmark)
endif()
