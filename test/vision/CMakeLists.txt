# Tests of vision/: camera model, frames, blobs, blink codes, detector, tools, real frames.
add_executable(test_vision
  test_ocam_model.cpp
  test_camera_frames.cpp
  test_blob.cpp
  test_blink_code.cpp
  test_detector.cpp
  test_real_frames.cpp
  test_tools.cpp
  test_detect_limits.cpp)
target_link_libraries(test_vision PRIVATE glint_vision glint_test_support GTest::gtest_main)
target_compile_definitions(test_vision PRIVATE
  GLINT_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
  GLINT_OCAM_BIN="$<TARGET_FILE:glint-ocam>"
  GLINT_DETECT_BIN="$<TARGET_FILE:glint-detect>")
add_dependencies(test_vision glint-ocam glint-detect)
gtest_discover_tests(test_vision TEST_PREFIX "vision." DISCOVERY_TIMEOUT 60)

if(GLINT_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  add_executable(bench_vision bench_vision.cpp)
  target_link_libraries(bench_vision PRIVATE glint_vision glint_test_support benchmark::benchmark)
  target_compile_definitions(bench_vision PRIVATE
    GLINT_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
endif()
