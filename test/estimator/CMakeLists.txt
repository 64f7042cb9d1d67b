# Tests of the estimator room, one file per module: trilateration, the AML pose estimator and the
# EKF baseline, the CSV tools, the fusion, SwarmEstimator's pieces, the UWB covariance, the lever
# arms, the NLOS accounting, the rejoin policy (glint_estimator_tests); the reflection estimator and
# the marker-spacing baseline (test_reflection); the localizer's sources, the swarm estimator and
# the joint refinement on simulated sensors (test_localizer).
add_executable(glint_estimator_tests
  test_trilateration.cpp
  test_pose.cpp
  test_heading_track.cpp
  test_peer_vectors.cpp
  test_tools.cpp
  test_pose_fusion.cpp test_covariance_checks.cpp test_uwb_height.cpp
  test_block_cholesky.cpp test_swarm_history.cpp
  test_velocity_history.cpp test_pairwise_bank.cpp test_joint_window.cpp test_heading_prior_book.cpp
  test_joint_scheduler.cpp
  test_uwb_covariance.cpp test_lever_arm.cpp test_robust_ranges.cpp test_rejoin_policy.cpp)
target_link_libraries(glint_estimator_tests PRIVATE glint_estimator glint_localizer glint_estimator_node glint_test_support
  GTest::gtest_main)
target_compile_definitions(glint_estimator_tests PRIVATE
  GLINT_TRILATERATE_EXE="$<TARGET_FILE:glint-trilaterate>"
  GLINT_POSE_EXE="$<TARGET_FILE:glint-pose>")
add_dependencies(glint_estimator_tests glint-trilaterate glint-pose)
gtest_discover_tests(glint_estimator_tests TEST_PREFIX "estimator." DISCOVERY_TIMEOUT 60)

# The reflection estimator (paper 000) and the marker-spacing baseline.
add_executable(test_reflection
  test_reflection_geometry.cpp
  test_reflection_filter.cpp
  test_marker_baseline.cpp
  test_reflection_accuracy.cpp
  test_reflection_range.cpp)
target_link_libraries(test_reflection PRIVATE glint_estimator glint_vision glint_test_support GTest::gtest_main)
target_compile_definitions(test_reflection PRIVATE
  GLINT_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
  GLINT_REFLECT_EXE="$<TARGET_FILE:glint-reflect>")
add_dependencies(test_reflection glint-reflect)
gtest_discover_tests(test_reflection TEST_PREFIX "reflection." DISCOVERY_TIMEOUT 60)

# The localizer: each source's status, the range window, the fused pose's sources; the swarm
# estimator and the joint refinement. The simulated sensors (sensor_simulator.hpp) run the sim
# world through the agents' AgentStateBuilder, hence glint_sim and glint_agent.
add_executable(test_localizer test_sources.cpp test_swarm_estimator.cpp test_joint_refiner.cpp test_stray_reflections.cpp
  test_estimator_sanity.cpp test_swarm_scale.cpp)
target_link_libraries(test_localizer PRIVATE glint_estimator_node glint_agent glint_sim GTest::gtest_main)
target_compile_definitions(test_localizer PRIVATE GLINT_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
gtest_discover_tests(test_localizer DISCOVERY_TIMEOUT 60)

# Antennas off the body origin (lever arms, two tags) and NLOS ranges on simulated flights.
add_executable(test_lever_arm_nlos test_lever_arm_nlos.cpp)
target_link_libraries(test_lever_arm_nlos PRIVATE glint_estimator_node glint_agent glint_sim GTest::gtest_main)
gtest_discover_tests(test_lever_arm_nlos DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)
# Warm restart: the checkpoint (round trip, hostile and old checkpoints, atomic replacement) and
# the swarm estimator resumed from it on a simulated flight.
add_executable(test_warm_restart test_checkpoint.cpp test_warm_start.cpp test_heading_prior.cpp)
target_link_libraries(test_warm_restart PRIVATE glint_estimator_process glint_agent glint_sim GTest::gtest_main)
gtest_discover_tests(test_warm_restart DISCOVERY_TIMEOUT 60)

# A neighbour back from a long silence: started afresh, invalid until re-acquired (offline flight).
add_executable(test_rejoin test_rejoin.cpp)
target_link_libraries(test_rejoin PRIVATE glint_estimator_node glint_agent glint_sim GTest::gtest_main)
gtest_discover_tests(test_rejoin DISCOVERY_TIMEOUT 60)

# The swarm bus's digest of an observer's relative poses.
add_executable(test_pose_summary test_pose_summary.cpp)
target_link_libraries(test_pose_summary PRIVATE glint_estimator_node GTest::gtest_main)
gtest_discover_tests(test_pose_summary DISCOVERY_TIMEOUT 60)

if(GLINT_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  add_executable(glint_bench_estimator bench_estimator.cpp)
  target_link_libraries(glint_bench_estimator PRIVATE glint_estimator benchmark::benchmark)
  add_executable(bench_reflection bench_reflection.cpp)
  target_link_libraries(bench_reflection PRIVATE glint_estimator glint_vision benchmark::benchmark)
  target_compile_definitions(bench_reflection PRIVATE GLINT_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  # Time per SwarmEstimator::estimates() call, pairwise vs joint.
  add_executable(bench_swarm bench_swarm.cpp)
  target_link_libraries(bench_swarm PRIVATE glint_estimator_node glint_agent glint_sim benchmark::benchmark)
  # CPU per observer as the swarm grows (N = 5..40), estimates() per call, heading solve vs tracking.
  add_executable(bench_scale bench_scale.cpp)
  target_link_libraries(bench_scale PRIVATE glint_estimator_node glint_agent glint_sim benchmark::benchmark)
endif()

# One file per estimator source without a test of its own: the node's message conversions, the
# recursive objective against a brute-force sum, the range, UWB and status sources, the swarm
# estimator's parameters and its warm restart state, the AML estimator's heading track and gate,
# the marker-baseline and reflection sources.
add_executable(test_estimator_units test_node_messages.cpp test_pose_recursion.cpp test_range_source.cpp
  test_source_status.cpp test_swarm_estimator_params.cpp test_swarm_estimator_warm.cpp test_uwb_source.cpp
  test_aml_pose_estimator.cpp test_marker_baseline_source.cpp test_reflection_source.cpp)
target_link_libraries(test_estimator_units PRIVATE glint_estimator_node GTest::gtest_main)
gtest_discover_tests(test_estimator_units TEST_PREFIX "estimator." DISCOVERY_TIMEOUT 60)
# glint-estimator's settings and options (estimator_process.cpp's plain functions), no bus.
add_executable(test_estimator_process_options test_estimator_process.cpp)
target_link_libraries(test_estimator_process_options PRIVATE glint_estimator_process GTest::gtest_main)
gtest_discover_tests(test_estimator_process_options TEST_PREFIX "estimator." DISCOVERY_TIMEOUT 30)
# EstimatorProcess's warm restart (estimator_checkpointing.cpp) over memq://: the checkpoint's
# period, resumed, refused and replaced checkpoints.
add_executable(test_estimator_checkpointing test_estimator_checkpointing.cpp)
target_link_libraries(test_estimator_checkpointing PRIVATE glint_estimator_process GTest::gtest_main)
gtest_discover_tests(test_estimator_checkpointing TEST_PREFIX "estimator." DISCOVERY_TIMEOUT 30)
