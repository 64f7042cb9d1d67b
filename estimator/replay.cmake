# glint-replay: the estimators (and, on request, the controllers) offline over a recorded log,
# deterministically. Included at the end of estimator/CMakeLists.txt.
add_executable(glint-replay ${CMAKE_CURRENT_LIST_DIR}/tools/replay_main.cpp)
# glint_controller_node (controller/) and glint_sim (sim/, for --scenario) are defined after
# estimator/; CMake resolves the target names at generation time.
target_link_libraries(glint-replay PRIVATE glint_estimator_node glint_controller_node glint_sim glint_lcmtypes CLI11::CLI11 Threads::Threads)
