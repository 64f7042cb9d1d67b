# The dataset importers: parsers on the real excerpts in test/data and on damaged copies of them
# (truncated, wrong columns, non-finite and absurd values), and glint-import -> glint-replay ->
# glint-eval end to end against the motion capture (TIERS: aml against the ekf baseline; MILUV).
if(TARGET glint_import_log)
  add_executable(test_importers test_importers.cpp)
  target_link_libraries(test_importers PRIVATE glint_import_log glint_test_support GTest::gtest_main)
  gtest_discover_tests(test_importers TEST_PREFIX "importers." DISCOVERY_TIMEOUT 30)

  find_package(nlohmann_json 3 REQUIRED)
  add_executable(test_import_pipeline test_import_pipeline.cpp)
  target_link_libraries(test_import_pipeline PRIVATE glint_test_support nlohmann_json::nlohmann_json GTest::gtest_main)
  target_compile_definitions(test_import_pipeline PRIVATE GLINT_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}")
  add_dependencies(test_import_pipeline glint-import glint-replay glint-eval)
  gtest_discover_tests(test_import_pipeline TEST_PREFIX "importers." DISCOVERY_TIMEOUT 30 PROPERTIES TIMEOUT 120)
endif()

# MAVLink telemetry (tlog and raw) as the live bridge's ODOM_<i>.
if(TARGET glint_import_mavlink)
  add_executable(test_mavlink_log test_mavlink_log.cpp)
  target_link_libraries(test_mavlink_log PRIVATE glint_import_mavlink GTest::gtest_main)
  gtest_discover_tests(test_mavlink_log TEST_PREFIX "importers.")
endif()

# The dataset structs' counts and their description (importers/dataset.hpp), plain C++.
add_executable(test_dataset test_dataset.cpp)
target_link_libraries(test_dataset PRIVATE glint_importers GTest::gtest_main)
gtest_discover_tests(test_dataset TEST_PREFIX "importers." DISCOVERY_TIMEOUT 30)
