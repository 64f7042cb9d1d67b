# The LinkTrack (NLink) codec: hand-built frames from the documented layout, the stream parser's
# rules, the encoder; and the parser fuzzed (a million random and mutated frames, a few seconds).
add_executable(test_linktrack test_linktrack.cpp test_linktrack_fuzz.cpp alloc_count.cpp)
target_link_libraries(test_linktrack PRIVATE glint_linktrack GTest::gtest_main)
gtest_discover_tests(test_linktrack TEST_PREFIX "linktrack.")

if(GLINT_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  # Parsing per range: NodeFrame2 with 4 and 10 nodes (and NodeFrame3), and the encoder.
  add_executable(bench_linktrack bench_linktrack.cpp)
  target_link_libraries(bench_linktrack PRIVATE glint_linktrack benchmark::benchmark)
endif()
