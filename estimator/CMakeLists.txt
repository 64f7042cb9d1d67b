# estimator/: the estimation algorithms (glint_estimator: UWB trilateration, the pairwise pose
# estimators, the swarm estimator and joint refinement, the reflection estimator, the marker
# baseline and the fusion; Eigen only: no LCM, no OpenCV), the localizer (glint_localizer: the
# per-source modules and the fusion of one observer), the estimator node (glint messages in and
# out, no transport) and the glint-estimator process, plus the CSV tools.
add_library(glint_estimator STATIC
  range_qcqp.cpp
  trilateration.cpp
  aml_pose_estimator.cpp
  ekf_pose_estimator.cpp
  csv_io.cpp
  swarm_estimator.cpp
  swarm_estimator_warm.cpp
  velocity_history.cpp pairwise_bank.cpp joint_window.cpp heading_prior_book.cpp joint_scheduler.cpp
  joint_refiner.cpp block_cholesky.cpp
  reflection.cpp reflection_depth.cpp
  marker_baseline.cpp
  pose_fusion.cpp)
glint_room(glint_estimator estimator)
target_link_libraries(glint_estimator PUBLIC glint_geometry glint_sanity Eigen3::Eigen)

# The localizer: one module per measurement source (sources/: UWB, reflection, marker baseline,
# range; each with its measurement formation, gate, timeout and status) and the fusion on top.
# Plain structs in and out, no LCM; the camera sources turn pixels into bearings with the camera
# model, hence glint_vision.
add_library(glint_localizer STATIC
  sources/source_status.cpp
  sources/camera_frame.cpp sources/stray_reflections.cpp
  sources/uwb_source.cpp
  sources/uwb_covariance.cpp
  sources/uwb_consistency.cpp
  sources/uwb_height.cpp
  sources/range_source.cpp
  sources/reflection_source.cpp
  sources/reflection_covariance.cpp
  sources/marker_baseline_source.cpp
  localizer.cpp)
target_link_libraries(glint_localizer PUBLIC glint_estimator glint_vision)

# The node: glint messages to the localizer's plain structs and its estimates to relative_poses_t.
add_library(glint_estimator_node STATIC estimator_node.cpp node_messages.cpp rejoin_policy.cpp pose_summary.cpp)
target_link_libraries(glint_estimator_node PUBLIC glint_localizer glint_lcmtypes glint_sanity_messages)

# The process object: the node on a bus (live or log), with its settings and options.
add_library(glint_estimator_process STATIC estimator_process.cpp estimator_checkpointing.cpp checkpoint.cpp)
find_package(nlohmann_json 3 REQUIRED)
target_link_libraries(glint_estimator_process PUBLIC glint_estimator_node glint_runtime PRIVATE nlohmann_json::nlohmann_json)

add_executable(glint-estimator estimator_main.cpp)
target_link_libraries(glint-estimator PRIVATE glint_estimator_process)

add_executable(glint-trilaterate tools/trilaterate_main.cpp)
target_link_libraries(glint-trilaterate PRIVATE glint_cli glint_estimator CLI11::CLI11)

add_executable(glint-pose tools/pose_main.cpp)
target_link_libraries(glint-pose PRIVATE glint_cli glint_estimator CLI11::CLI11)

add_executable(glint-reflect tools/reflect_main.cpp)
target_link_libraries(glint-reflect PRIVATE glint_cli glint_estimator glint_vision CLI11::CLI11)

# The four layers, lowest first: the algorithms (Eigen only) must not see the localizer, the
# localizer not the node, the node not the process.
glint_layers(estimator glint_estimator glint_localizer glint_estimator_node glint_estimator_process)
