# glint-export mcap: the writer and the conversion, read back by @mcap/core (test/export/node,
# installed by scripts/setup from its lock file; the tests skip without it).
find_package(nlohmann_json 3 REQUIRED)
add_executable(test_mcap_export test_mcap_export.cpp)
target_include_directories(test_mcap_export PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../runtime)  # process_harness.hpp
target_link_libraries(test_mcap_export PRIVATE glint_export glint_runtime nlohmann_json::nlohmann_json GTest::gtest_main)
target_compile_definitions(test_mcap_export PRIVATE GLINT_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}"
                           GLINT_MCAP_PEER_DIR="${CMAKE_CURRENT_SOURCE_DIR}/node")
add_dependencies(test_mcap_export glint-export glint-launch glint-sim glint-agent glint-estimator glint-controller glint-record)
gtest_discover_tests(test_mcap_export DISCOVERY_TIMEOUT 30 PROPERTIES TIMEOUT 120 LABELS multiprocess)

# The JSON text of each field kind (export/json_out.hpp), header-only: the MCAP writer's library
# gives it the export room's headers.
add_executable(test_json_out test_json_out.cpp)
target_link_libraries(test_json_out PRIVATE glint_mcap GTest::gtest_main)
gtest_discover_tests(test_json_out TEST_PREFIX "export." DISCOVERY_TIMEOUT 30)
