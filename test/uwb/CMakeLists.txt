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

# The UWB driver (glint_uwb_driver) on hand-built frames: node map and tags, refusals, the u32 wrap
# of the module's time, drift followed (host clock), device clock exact, radio lost, capture-file
# pacing; and glint-uwb end to end (a capture file and a pseudo-terminal to UWB_RANGE over udpm in
# the test's private network namespace, test/runtime/process_harness.hpp; skipped without root).
find_package(nlohmann_json 3 REQUIRED)  # imported targets are per directory
add_executable(test_uwb_driver test_uwb_driver.cpp)
target_link_libraries(test_uwb_driver PRIVATE glint_uwb_driver glint_runtime glint_lcmtypes nlohmann_json::nlohmann_json
  GTest::gtest_main)
target_include_directories(test_uwb_driver PRIVATE ${PROJECT_SOURCE_DIR}/test/runtime)  # process_harness.hpp
target_compile_definitions(test_uwb_driver PRIVATE GLINT_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}")
add_dependencies(test_uwb_driver glint-uwb)
gtest_discover_tests(test_uwb_driver TEST_PREFIX "uwb." DISCOVERY_TIMEOUT 30 PROPERTIES TIMEOUT 60)

# The antenna-delay calibration (glint_uwb_calibration) on ranges from a known model (bias within
# 1 cm and its CI, the CI's coverage over 200 seeds, the refusals), and glint-uwb-calibrate end to
# end on a capture file built with encodeNodeFrame2 and on a glint log.
add_executable(test_antenna_calibration test_antenna_calibration.cpp)
target_link_libraries(test_antenna_calibration PRIVATE glint_uwb_calibration glint_runtime glint_lcmtypes GTest::gtest_main)
target_compile_definitions(test_antenna_calibration PRIVATE GLINT_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}")
add_dependencies(test_antenna_calibration glint-uwb-calibrate)
gtest_discover_tests(test_antenna_calibration TEST_PREFIX "uwb." DISCOVERY_TIMEOUT 30 PROPERTIES TIMEOUT 120)

# UwbProcess in this process over memq:// (a fast capture file to UWB_RANGE exactly, the stopping
# heartbeat's counts), its options and the driver configuration they give.
add_executable(test_uwb_process test_uwb_process.cpp)
target_link_libraries(test_uwb_process PRIVATE glint_uwb_process GTest::gtest_main)
gtest_discover_tests(test_uwb_process TEST_PREFIX "uwb." DISCOVERY_TIMEOUT 30 PROPERTIES TIMEOUT 60)
