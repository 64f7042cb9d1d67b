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

# Crafted logs (2 GB record, flipped bytes, inflated counts) against the glint-eval and
# glint-replay binaries: no crash, bounded memory, exit 3 unless --tolerate-corrupt.
if(TARGET glint-eval AND TARGET glint-replay)
  add_executable(test_crafted_logs test_crafted_logs.cpp)
  target_link_libraries(test_crafted_logs PRIVATE glint_lcmtypes GTest::gtest_main)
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
