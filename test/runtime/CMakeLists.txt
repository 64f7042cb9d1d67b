# The bus over memq and file://, and the processes over udpm inside a private network namespace.
add_executable(test_runtime test_bus.cpp test_log_bus.cpp test_hostile_decode.cpp test_signing.cpp)
target_link_libraries(test_runtime PRIVATE glint_runtime GTest::gtest_main)
gtest_discover_tests(test_runtime DISCOVERY_TIMEOUT 30)

add_executable(test_processes test_processes.cpp)
target_link_libraries(test_processes PRIVATE glint_runtime GTest::gtest_main)
target_compile_definitions(test_processes PRIVATE GLINT_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}")
add_dependencies(test_processes glint-sim glint-agent glint-sim-agent glint-estimator glint-controller glint-launch)
gtest_discover_tests(test_processes DISCOVERY_TIMEOUT 30 PROPERTIES TIMEOUT 60 LABELS multiprocess)

if(GLINT_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  # µs per message to sign and to verify (a swarm key's cost).
  add_executable(bench_signing bench_signing.cpp)
  target_link_libraries(bench_signing PRIVATE glint_runtime benchmark::benchmark)
endif()
