# glint-view: the model (no LCM, no HTTP), the HTTP server against hostile requests, the process
# under a flood of malformed messages, and the page in headless Chromium against a live swarm.
find_package(nlohmann_json 3 REQUIRED)

add_executable(test_view_model test_swarm_view.cpp)
target_link_libraries(test_view_model PRIVATE glint_view nlohmann_json::nlohmann_json GTest::gtest_main)
gtest_discover_tests(test_view_model DISCOVERY_TIMEOUT 30)

add_executable(test_view_inputs test_view_inputs.cpp)
target_link_libraries(test_view_inputs PRIVATE glint_view_inputs GTest::gtest_main)
gtest_discover_tests(test_view_inputs DISCOVERY_TIMEOUT 30)

add_executable(test_view_http test_view_http.cpp)
target_link_libraries(test_view_http PRIVATE glint_view_http GTest::gtest_main Threads::Threads)
target_compile_definitions(test_view_http PRIVATE GLINT_VIEW_PAGE_DIR="${PROJECT_SOURCE_DIR}/view/page")
gtest_discover_tests(test_view_http DISCOVERY_TIMEOUT 30 PROPERTIES TIMEOUT 60)

# BoundedServer alone, small limits: the head's limit to the byte and per request, its timeout,
# the body's limit, the refusals reported. Its header needs cpp-httplib's compile flags.
find_package(PkgConfig REQUIRED)
pkg_check_modules(CPPHTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
add_executable(test_bounded_server test_bounded_server.cpp)
target_link_libraries(test_bounded_server PRIVATE glint_view_http PkgConfig::CPPHTTPLIB GTest::gtest_main Threads::Threads)
gtest_discover_tests(test_bounded_server DISCOVERY_TIMEOUT 30 PROPERTIES TIMEOUT 60)

# The process (flood) and the page in headless Chromium against a live swarm, in private network
# namespaces. glint-launch and the swarm's processes come from GLINT_BIN_DIR (default: this build's
# bin/); the page test skips without chromium or glint-launch.
add_executable(test_view_process test_view_process.cpp)
target_link_libraries(test_view_process PRIVATE glint_runtime nlohmann_json::nlohmann_json GTest::gtest_main Threads::Threads)
target_include_directories(test_view_process PRIVATE ${PROJECT_SOURCE_DIR}/test/runtime)
target_compile_definitions(test_view_process PRIVATE GLINT_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}"
                           GLINT_VIEW_BIN="$<TARGET_FILE:glint-view>")
add_dependencies(test_view_process glint-view)
gtest_discover_tests(test_view_process DISCOVERY_TIMEOUT 30 PROPERTIES TIMEOUT 120 RUN_SERIAL TRUE LABELS multiprocess)
