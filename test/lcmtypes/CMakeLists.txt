add_executable(test_lcmtypes test_messages.cpp test_bus.cpp)
target_link_libraries(test_lcmtypes PRIVATE glint_runtime GTest::gtest_main)
gtest_discover_tests(test_lcmtypes DISCOVERY_TIMEOUT 30)

add_executable(test_processes test_processes.cpp)
target_link_libraries(test_processes PRIVATE glint_runtime GTest::gtest_main)
target_compile_definitions(test_processes PRIVATE GLINT_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}")
add_dependencies(test_processes glint-sim glint-agent glint-estimator glint-controller glint-launch)
gtest_discover_tests(test_processes DISCOVERY_TIMEOUT 30 PROPERTIES TIMEOUT 60 LABELS multiprocess)

find_package(nlohmann_json 3 REQUIRED)  # imported targets are per directory
add_executable(test_replay test_replay.cpp)
target_link_libraries(test_replay PRIVATE glint_runtime nlohmann_json::nlohmann_json GTest::gtest_main)
target_compile_definitions(test_replay PRIVATE GLINT_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}")
add_dependencies(test_replay glint-sim glint-agent glint-estimator glint-controller glint-launch glint-eval glint-replay)
gtest_discover_tests(test_replay DISCOVERY_TIMEOUT 30 PROPERTIES TIMEOUT 60 LABELS multiprocess)
