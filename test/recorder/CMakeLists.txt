# The recorder: its writer and the kernel drop count (unit), glint-record under a flood beside
# lcm-logger and with the disk full (multi-process, in a private network namespace).
find_package(nlohmann_json 3 REQUIRED)
add_executable(test_record_writer test_record_writer.cpp test_log_join.cpp)
target_link_libraries(test_record_writer PRIVATE glint_recorder GTest::gtest_main)
gtest_discover_tests(test_record_writer DISCOVERY_TIMEOUT 30)

add_executable(test_record_process test_record_process.cpp)
target_include_directories(test_record_process PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../runtime)  # process_harness.hpp
target_link_libraries(test_record_process PRIVATE glint_runtime nlohmann_json::nlohmann_json GTest::gtest_main)
target_compile_definitions(test_record_process PRIVATE GLINT_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}")
add_dependencies(test_record_process glint-record)
gtest_discover_tests(test_record_process DISCOVERY_TIMEOUT 30 PROPERTIES TIMEOUT 120 LABELS multiprocess)
