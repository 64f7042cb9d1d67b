# glint_eval metrics (hand-computed cases) and glint-eval end to end on synthetic LCM logs.
if(TARGET glint_eval AND TARGET glint-eval)
  find_package(nlohmann_json 3 REQUIRED)  # imported targets are per directory
  add_executable(test_eval test_eval_metrics.cpp test_eval_tool.cpp test_consistency.cpp)
  target_link_libraries(test_eval PRIVATE glint_eval glint_estimator glint_lcmtypes nlohmann_json::nlohmann_json GTest::gtest_main)
  # The end-to-end tests run the glint-eval binary from the build's bin folder.
  target_compile_definitions(test_eval PRIVATE GLINT_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}")
  add_dependencies(test_eval glint-eval)
  gtest_discover_tests(test_eval DISCOVERY_TIMEOUT 30 PROPERTIES TIMEOUT 120)
endif()

# glint-replay against live runs (multi-process, in a private network namespace).
add_executable(test_replay test_replay.cpp)
target_include_directories(test_replay PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../runtime)  # process_harness.hpp
target_link_libraries(test_replay PRIVATE glint_runtime nlohmann_json::nlohmann_json GTest::gtest_main)
target_compile_definitions(test_replay PRIVATE GLINT_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}")
add_dependencies(test_replay glint-sim glint-agent glint-sim-agent glint-estimator glint-controller glint-launch glint-eval glint-replay)
gtest_discover_tests(test_replay DISCOVERY_TIMEOUT 30 PROPERTIES TIMEOUT 60 LABELS multiprocess)

# The swarm configuration: scenario + overrides -> settings, and exact arguments.
add_executable(test_swarm_config test_swarm_config.cpp)
target_link_libraries(test_swarm_config PRIVATE glint_swarm GTest::gtest_main)
gtest_discover_tests(test_swarm_config DISCOVERY_TIMEOUT 30)

# glint-launch's supervision: the restart policy, the scheduled kills, the supervised set; the
# recovery figures of a kill on hand-made error series.
add_executable(test_supervisor test_supervisor.cpp test_recovery.cpp)
target_link_libraries(test_supervisor PRIVATE glint_swarm glint_eval GTest::gtest_main)
gtest_discover_tests(test_supervisor DISCOVERY_TIMEOUT 30)

# Supervision and warm restart end to end (multi-process, in a private network namespace): an
# estimator, an agent and a controller killed mid-run, restarted, recovered; summary.json counts it.
add_executable(test_supervised_swarm test_supervised_swarm.cpp)
target_include_directories(test_supervised_swarm PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../runtime)  # process_harness.hpp
target_link_libraries(test_supervised_swarm PRIVATE glint_runtime nlohmann_json::nlohmann_json GTest::gtest_main)
target_compile_definitions(test_supervised_swarm PRIVATE GLINT_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}"
  GLINT_TEST_SCENARIO="${CMAKE_CURRENT_SOURCE_DIR}/data/restart-short.yaml")
add_dependencies(test_supervised_swarm glint-sim glint-agent glint-sim-agent glint-estimator glint-controller glint-launch glint-eval)
gtest_discover_tests(test_supervised_swarm DISCOVERY_TIMEOUT 30 PROPERTIES TIMEOUT 180 LABELS multiprocess)

# Crafted logs (2 GB record, flipped bytes, inflated counts) against the glint-eval and
# glint-replay binaries: no crash, bounded memory, exit 3 unless --tolerate-corrupt.
if(TARGET glint-eval AND TARGET glint-replay)
  add_executable(test_crafted_logs test_crafted_logs.cpp)
  target_link_libraries(test_crafted_logs PRIVATE glint_lcmtypes nlohmann_json::nlohmann_json GTest::gtest_main)
  target_compile_definitions(test_crafted_logs PRIVATE GLINT_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}")
  add_dependencies(test_crafted_logs glint-eval glint-replay)
  gtest_discover_tests(test_crafted_logs DISCOVERY_TIMEOUT 30 PROPERTIES TIMEOUT 120)
endif()

# A swarm with a swarm key under spoofing from a keyless process (multi-process, in a private
# network namespace): refused and counted, formation error as a clean run's; eval and replay of
# the signed log.
add_executable(test_signed_swarm test_signed_swarm.cpp)
target_include_directories(test_signed_swarm PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../runtime)  # process_harness.hpp
target_link_libraries(test_signed_swarm PRIVATE glint_runtime nlohmann_json::nlohmann_json GTest::gtest_main)
target_compile_definitions(test_signed_swarm PRIVATE GLINT_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}")
add_dependencies(test_signed_swarm glint-sim glint-agent glint-sim-agent glint-estimator glint-controller glint-launch glint-eval glint-replay)
gtest_discover_tests(test_signed_swarm DISCOVERY_TIMEOUT 30 PROPERTIES TIMEOUT 240 LABELS multiprocess)

# Every process's and tool's command-line checks (bad options: exit code 2 and a reason).
add_executable(test_options test_options.cpp)
target_include_directories(test_options PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../runtime)  # process_harness.hpp
target_link_libraries(test_options PRIVATE glint_runtime GTest::gtest_main)
target_compile_definitions(test_options PRIVATE GLINT_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}")
add_dependencies(test_options glint-sim glint-agent glint-sim-agent glint-estimator glint-controller glint-launch glint-replay glint-status)
gtest_discover_tests(test_options DISCOVERY_TIMEOUT 30 PROPERTIES TIMEOUT 120 LABELS multiprocess)

# Per-host launch: the aircraft list, the TTL, the multicast route, the watch of another host's
# simulator.
add_executable(test_host_launch test_host_launch.cpp)
target_link_libraries(test_host_launch PRIVATE glint_swarm GTest::gtest_main)
gtest_discover_tests(test_host_launch DISCOVERY_TIMEOUT 30)

# A swarm across three hosts: three network namespaces on a bridge in the test's own namespace,
# udpm ttl=1, per-host glint-launch; the one-host run's figures within 10 % (multi-process).
add_executable(test_lan test_lan.cpp)
target_include_directories(test_lan PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../runtime)  # process_harness.hpp
target_link_libraries(test_lan PRIVATE glint_runtime nlohmann_json::nlohmann_json GTest::gtest_main)
target_compile_definitions(test_lan PRIVATE GLINT_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}")
add_dependencies(test_lan glint-sim glint-agent glint-sim-agent glint-estimator glint-controller glint-launch glint-eval)
gtest_discover_tests(test_lan DISCOVERY_TIMEOUT 30 PROPERTIES TIMEOUT 240 LABELS multiprocess)
# A scenario's swarm_key: glint-launch refuses a bad key before starting anything and hands a
# good one to every child (multi-process, in a private network namespace).
add_executable(test_scenario_key test_scenario_key.cpp)
target_include_directories(test_scenario_key PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../runtime)  # process_harness.hpp
target_link_libraries(test_scenario_key PRIVATE glint_runtime nlohmann_json::nlohmann_json GTest::gtest_main)
target_compile_definitions(test_scenario_key PRIVATE GLINT_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}")
add_dependencies(test_scenario_key glint-sim glint-agent glint-sim-agent glint-estimator glint-controller glint-launch glint-eval)
gtest_discover_tests(test_scenario_key DISCOVERY_TIMEOUT 30 PROPERTIES TIMEOUT 120 LABELS multiprocess)
# A scenario's faults and phases, and the figures per phase.
add_executable(test_fault_plan test_fault_plan.cpp)
target_link_libraries(test_fault_plan PRIVATE glint_swarm glint_eval GTest::gtest_main)
gtest_discover_tests(test_fault_plan DISCOVERY_TIMEOUT 30)

# A live swarm with injected faults: loss, and the leader silent (multi-process, in a namespace).
add_executable(test_faulty_swarm test_faulty_swarm.cpp)
target_include_directories(test_faulty_swarm PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../runtime)  # process_harness.hpp
target_link_libraries(test_faulty_swarm PRIVATE glint_runtime nlohmann_json::nlohmann_json GTest::gtest_main)
target_compile_definitions(test_faulty_swarm PRIVATE GLINT_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}"
                                                     GLINT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(test_faulty_swarm glint-sim glint-agent glint-sim-agent glint-estimator glint-controller glint-launch glint-eval)
gtest_discover_tests(test_faulty_swarm DISCOVERY_TIMEOUT 30 PROPERTIES TIMEOUT 120 LABELS multiprocess)
