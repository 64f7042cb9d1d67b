# Tests of the rendered UV camera (sim/camera_renderer): physics, determinism, and what the
# detector (vision/detector) finds on rendered frames.
add_executable(test_render test_camera_renderer.cpp test_render_detection.cpp)
target_link_libraries(test_render PRIVATE glint_sim glint_vision GTest::gtest_main)
target_compile_definitions(test_render PRIVATE GLINT_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}/../..")
gtest_discover_tests(test_render TEST_PREFIX "render." DISCOVERY_TIMEOUT 60)

if(GLINT_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  add_executable(bench_render bench_render.cpp)
  target_link_libraries(bench_render PRIVATE glint_sim glint_vision benchmark::benchmark)
  target_compile_definitions(bench_render PRIVATE GLINT_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}/../..")
endif()
