# The bus over memq and file://, and the processes over udpm inside a private network namespace.
add_executable(test_runtime test_bus.cpp test_bus_placement.cpp test_log_bus.cpp test_hostile_decode.cpp test_signing.cpp test_identity.cpp test_stop_watchdog.cpp test_traffic_table.cpp
  test_fault_injector.cpp)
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
  target_link_libraries(bench_signing PRIVATE glint_runtime glint_sanity_messages benchmark::benchmark)
endif()

# The watchdog protocol (sd_notify): notifier and listener, and a glint process against the test as
# its stand-in supervisor.
add_executable(test_service_notify test_service_notify.cpp)
target_link_libraries(test_service_notify PRIVATE glint_runtime GTest::gtest_main)
target_compile_definitions(test_service_notify PRIVATE GLINT_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}")
add_dependencies(test_service_notify glint-controller)
gtest_discover_tests(test_service_notify DISCOVERY_TIMEOUT 30 PROPERTIES TIMEOUT 60)

# Every live process type under a flood of hostile messages (one test per process type, each in
# its own network namespace, so that ctest -j runs them side by side).
add_executable(test_fuzz_processes test_fuzz_processes.cpp)
target_link_libraries(test_fuzz_processes PRIVATE glint_runtime glint_sanity_messages GTest::gtest_main Threads::Threads)
target_compile_definitions(test_fuzz_processes PRIVATE GLINT_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}")
add_dependencies(test_fuzz_processes glint-sim glint-agent glint-sim-agent glint-estimator glint-controller)
# RUN_SERIAL: the floods load both cores; beside them a live swarm run (test_replay) starves and
# loses messages.
gtest_discover_tests(test_fuzz_processes DISCOVERY_TIMEOUT 30 PROPERTIES TIMEOUT 90 RUN_SERIAL TRUE LABELS multiprocess)

# The runtime's plain pieces, one file each: the LCM URL arithmetic, the command-line checks, the
# data folder lookup, the fault spec (bounds, arguments round trip), the raw serial opener on a
# pseudo-terminal.
add_executable(test_runtime_units test_lcm_url.cpp test_buses_file.cpp test_cli_checks.cpp test_data_dir.cpp test_fault_spec.cpp
  test_serial_port.cpp)
target_link_libraries(test_runtime_units PRIVATE glint_runtime glint_serial GTest::gtest_main)
target_compile_definitions(test_runtime_units PRIVATE GLINT_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}"
                                                    GLINT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(test_runtime_units DISCOVERY_TIMEOUT 30)
