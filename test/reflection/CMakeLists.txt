# Tests of the reflection estimator (paper 000) and the marker-spacing baseline (issue 5, items 4-5, 7).
add_executable(test_reflection
  test_reflection_geometry.cpp
  test_reflection_filter.cpp
  test_marker_baseline.cpp
  test_reflection_accuracy.cpp)
target_link_libraries(test_reflection PRIVATE glint_estimator glint_vision glint_test_support GTest::gtest_main)
target_compile_definitions(test_reflection PRIVATE
  GLINT_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
  GLINT_REFLECT_EXE="$<TARGET_FILE:glint-reflect>")
add_dependencies(test_reflection glint-reflect)
gtest_discover_tests(test_reflection TEST_PREFIX "reflection." DISCOVERY_TIMEOUT 60)

if(GLINT_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  add_executable(bench_reflection bench_reflection.cpp)
  target_link_libraries(bench_reflection PRIVATE glint_estimator glint_vision benchmark::benchmark)
  target_compile_definitions(bench_reflection PRIVATE GLINT_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
endif()
