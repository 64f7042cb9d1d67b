# A test that starts the swarm's processes (in a private network namespace, see
# test/runtime/process_harness.hpp): the harness, the bin folder as GLINT_BIN_DIR, the processes built
# first, the multiprocess label. SERIAL: nothing else runs beside it. TOOLS: the other binaries it runs.
function(glint_process_test name)
  cmake_parse_arguments(T "SERIAL" "TIMEOUT" "TOOLS;DEFINITIONS" ${ARGN})
  add_executable(${name} ${name}.cpp)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../runtime)  # process_harness.hpp
  target_link_libraries(${name} PRIVATE glint_runtime nlohmann_json::nlohmann_json GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE GLINT_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}" ${T_DEFINITIONS})
  add_dependencies(${name} glint-sim glint-agent glint-sim-agent glint-estimator glint-controller glint-launch ${T_TOOLS})
  set(properties TIMEOUT ${T_TIMEOUT} LABELS multiprocess)
  if(T_SERIAL)
    list(APPEND properties RUN_SERIAL TRUE)
  endif()
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 30 PROPERTIES ${properties})
endfunction()

# glint_eval metrics (hand-computed cases) and glint-eval end to end on synthetic LCM logs.
if(TARGET glint_eval AND TARGET glint-eval)
  find_package(nlohmann_json 3 REQUIRED)  # imported targets are per directory
  add_executable(test_eval test_eval_metrics.cpp test_eval_tool.cpp test_consistency.cpp test_bridge_summary.cpp)
  target_link_libraries(test_eval PRIVATE glint_eval glint_device_summary glint_estimator glint_lcmtypes nlohmann_json::nlohmann_json GTest::gtest_main)
  # The end-to-end tests run the glint-eval binary from the build's bin folder.
  target_compile_definitions(test_eval PRIVATE GLINT_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}")
  add_dependencies(test_eval glint-eval)
  gtest_discover_tests(test_eval DISCOVERY_TIMEOUT 30 PROPERTIES TIMEOUT 120)
endif()

# glint-replay against live runs (multi-process, in a private network namespace).
glint_process_test(test_replay TIMEOUT 60 TOOLS glint-eval glint-replay)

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
glint_process_test(test_supervised_swarm TIMEOUT 180 TOOLS glint-eval
  DEFINITIONS GLINT_TEST_SCENARIO="${CMAKE_CURRENT_SOURCE_DIR}/data/restart-short.yaml")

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
glint_process_test(test_signed_swarm TIMEOUT 240 TOOLS glint-eval glint-replay)

# Identities (multi-process, in a private network namespace): a compromised aircraft's own keys on
# other aircraft's channels change nothing (live, and exactly in eval and replay of the log); a
# flood of forged signatures does not starve a controller.
glint_process_test(test_identity_swarm TIMEOUT 240 TOOLS glint-eval glint-replay glint-keys)

# The devices scenario with --capture (multi-process, in a private network namespace): every drawn
# range reaches UWB_RANGE through the drivers, and glint-uwb on the captured bytes gives it back;
# a killed glint-uwb is restarted.
glint_process_test(test_devices_capture TIMEOUT 240 TOOLS glint-uwb glint-mavlink DEFINITIONS GLINT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# Every process's and tool's command-line checks (bad options: exit code 2 and a reason).
glint_process_test(test_options TIMEOUT 120 TOOLS glint-replay glint-status glint-keys)

# Per-host launch: the aircraft list, the TTL, the multicast route, the watch of another host's
# simulator.
add_executable(test_host_launch test_host_launch.cpp)
target_link_libraries(test_host_launch PRIVATE glint_swarm GTest::gtest_main)
gtest_discover_tests(test_host_launch DISCOVERY_TIMEOUT 30)

# A swarm across three hosts: three network namespaces on a bridge in the test's own namespace,
# udpm ttl=1, per-host glint-launch; the one-host run's figures within 10 % (multi-process).
# Two live swarms of 16 processes at speed 2 share the two cores: nothing else may run beside them.
glint_process_test(test_lan TIMEOUT 420 SERIAL TOOLS glint-eval)
# A scenario's swarm_key: glint-launch refuses a bad key before starting anything and hands a
# good one to every child (multi-process, in a private network namespace).
glint_process_test(test_scenario_key TIMEOUT 120 TOOLS glint-eval)
# A scenario's faults and phases, and the figures per phase.
add_executable(test_fault_plan test_fault_plan.cpp)
target_link_libraries(test_fault_plan PRIVATE glint_swarm glint_eval GTest::gtest_main)
gtest_discover_tests(test_fault_plan DISCOVERY_TIMEOUT 30)

# Hung processes: each kind stopped with SIGSTOP is found by its watchdog and restarted
# (multi-process, in a namespace).
glint_process_test(test_hang TIMEOUT 120 TOOLS glint-mavlink glint-uwb
  DEFINITIONS GLINT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# A live swarm with injected faults: loss, and the leader silent (multi-process, in a namespace).
glint_process_test(test_faulty_swarm TIMEOUT 120 TOOLS glint-eval
  DEFINITIONS GLINT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# One file per swarm/ source without a test of its own, on hand-made inputs: the per-pair
# figures, the FORMATION and TRUTH messages as the evaluation's shapes, the per-phase report.
add_executable(test_swarm_units test_eval_pairs.cpp test_formation_message.cpp test_truth_message.cpp
  test_phase_report.cpp)
target_link_libraries(test_swarm_units PRIVATE glint_eval glint_lcmtypes nlohmann_json::nlohmann_json GTest::gtest_main)
gtest_discover_tests(test_swarm_units TEST_PREFIX "swarm." DISCOVERY_TIMEOUT 30)
# The log scan on logs written by the test. log_scan.cpp is compiled in directly (it needs only
# the runtime's log reader), not through glint_swarm and everything that library links.
add_executable(test_log_scan test_log_scan.cpp ${PROJECT_SOURCE_DIR}/swarm/log_scan.cpp)
target_link_libraries(test_log_scan PRIVATE glint_device_summary glint_runtime glint_lcmtypes GTest::gtest_main)
gtest_discover_tests(test_log_scan TEST_PREFIX "swarm." DISCOVERY_TIMEOUT 30)
# glint-eval's and glint-launch's own sources (compiled into those programs, not a library): the
# dataset and robust-range sections, the restarts section, the launcher's live recovery view.
add_executable(test_eval_sections test_eval_dataset.cpp test_restarts_summary.cpp test_live_recovery.cpp
  ${PROJECT_SOURCE_DIR}/swarm/eval_dataset.cpp ${PROJECT_SOURCE_DIR}/swarm/restarts_summary.cpp
  ${PROJECT_SOURCE_DIR}/swarm/live_recovery.cpp)
target_link_libraries(test_eval_sections PRIVATE glint_eval glint_lcmtypes nlohmann_json::nlohmann_json spdlog::spdlog
  GTest::gtest_main)
gtest_discover_tests(test_eval_sections TEST_PREFIX "swarm." DISCOVERY_TIMEOUT 30)
# glint-eval's own reading and writing (compiled into that program, not a library) on a small log
# and a hand-built run: the log's contents, the CSV files and the plots step, summary.json.
add_executable(test_eval_files test_eval_log.cpp test_eval_output.cpp test_eval_summary.cpp
  ${PROJECT_SOURCE_DIR}/swarm/eval_log.cpp ${PROJECT_SOURCE_DIR}/swarm/eval_output.cpp
  ${PROJECT_SOURCE_DIR}/swarm/eval_summary.cpp ${PROJECT_SOURCE_DIR}/swarm/eval_dataset.cpp
  ${PROJECT_SOURCE_DIR}/swarm/restarts_summary.cpp)
target_link_libraries(test_eval_files PRIVATE glint_eval glint_device_summary glint_runtime glint_lcmtypes
  nlohmann_json::nlohmann_json spdlog::spdlog GTest::gtest_main)
gtest_discover_tests(test_eval_files TEST_PREFIX "swarm." DISCOVERY_TIMEOUT 30)
# Which swarm key a launched run signs with (swarm_key.hpp): hostile key files named with the scenario.
add_executable(test_swarm_key test_swarm_key.cpp)
target_link_libraries(test_swarm_key PRIVATE glint_swarm GTest::gtest_main)
gtest_discover_tests(test_swarm_key TEST_PREFIX "swarm." DISCOVERY_TIMEOUT 30)
