# swarm/: the swarm-wide tools, the one room that may use every other: glint-launch (start,
# watch and stop a swarm), glint-replay (the processes offline over a log) and glint-eval (a
# run's metrics against truth), with the evaluation library glint_eval.
find_package(nlohmann_json 3 REQUIRED)

add_library(glint_eval STATIC eval.cpp eval_pairs.cpp phase_eval.cpp recovery.cpp consistency.cpp camera_match.cpp)
glint_room(glint_eval swarm)
target_link_libraries(glint_eval PUBLIC glint_controller glint_geometry Eigen3::Eigen)

# The autopilot bridges' heartbeats over a run (summary.json's mavlink_bridges).
add_library(glint_device_summary STATIC bridge_summary.cpp radio_summary.cpp)
glint_room(glint_device_summary swarm)
target_link_libraries(glint_device_summary PUBLIC glint_lcmtypes nlohmann_json::nlohmann_json)

# The swarm configuration (scenario + overrides -> every process's settings) and the log scan.
add_library(glint_swarm STATIC swarm_config.cpp log_scan.cpp host_launch.cpp fault_plan.cpp supervisor.cpp
            supervised_set.cpp kill_schedule.cpp)
glint_room(glint_swarm swarm)
target_link_libraries(glint_swarm PUBLIC glint_sim glint_sim_uwb glint_agent glint_estimator_process glint_controller_process glint_runtime
                      nlohmann_json::nlohmann_json)

add_executable(glint-eval eval_main.cpp eval_log.cpp eval_output.cpp eval_summary.cpp eval_dataset.cpp restarts_summary.cpp)
target_link_libraries(glint-eval PRIVATE glint_eval glint_device_summary glint_runtime nlohmann_json::nlohmann_json CLI11::CLI11)
# Where scripts/plot_run.py lives; $GLINT_SCRIPTS_DIR overrides it at run time.
target_compile_definitions(glint-eval PRIVATE GLINT_SCRIPTS_DIR="${PROJECT_SOURCE_DIR}/scripts")

add_executable(glint-launch launch_main.cpp live_recovery.cpp restarts_summary.cpp)
target_link_libraries(glint-launch PRIVATE glint_swarm glint_eval nlohmann_json::nlohmann_json)
add_dependencies(glint-launch glint-record)  # it records every run with glint-record

add_executable(glint-replay replay_main.cpp)
target_link_libraries(glint-replay PRIVATE glint_swarm)
