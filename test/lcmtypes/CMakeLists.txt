# The message set: a round trip of every type in Release.
add_executable(test_lcmtypes test_messages.cpp)
target_link_libraries(test_lcmtypes PRIVATE glint_lcmtypes GTest::gtest_main)
gtest_discover_tests(test_lcmtypes DISCOVERY_TIMEOUT 30)

# The fuzzer's random-message makers, generated from the .lcm files (gen_fuzz_makers.py).
find_package(Python3 REQUIRED COMPONENTS Interpreter)
file(GLOB GLINT_FUZZ_LCM_FILES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/lcmtypes/*.lcm)
set(GLINT_FUZZ_MAKERS ${CMAKE_CURRENT_BINARY_DIR}/generated/glint/fuzz_makers.hpp)
add_custom_command(
  OUTPUT ${GLINT_FUZZ_MAKERS}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${CMAKE_CURRENT_BINARY_DIR}/generated/glint
  COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/gen_fuzz_makers.py ${GLINT_FUZZ_MAKERS}
          ${PROJECT_SOURCE_DIR}/lcmtypes/limits.yaml ${GLINT_FUZZ_LCM_FILES}
  DEPENDS ${GLINT_FUZZ_LCM_FILES} ${CMAKE_CURRENT_SOURCE_DIR}/gen_fuzz_makers.py ${PROJECT_SOURCE_DIR}/lcmtypes/gen_checks.py
          ${PROJECT_SOURCE_DIR}/lcmtypes/limits.yaml
  COMMENT "gen_fuzz_makers.py: the fuzzer's random messages"
  VERBATIM)
add_custom_target(glint_fuzz_makers DEPENDS ${GLINT_FUZZ_MAKERS})
add_library(glint_fuzz_cases INTERFACE)
target_include_directories(glint_fuzz_cases INTERFACE ${CMAKE_CURRENT_BINARY_DIR}/generated)
add_dependencies(glint_fuzz_cases glint_fuzz_makers)

# The pre-decode check under fuzzing (10^4 cases per type; the benchmark below runs 10^6).
add_executable(test_fuzz_decode test_fuzz_decode.cpp)
target_link_libraries(test_fuzz_decode PRIVATE glint_lcmtypes glint_fuzz_cases GTest::gtest_main)
gtest_discover_tests(test_fuzz_decode DISCOVERY_TIMEOUT 30)

if(GLINT_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  add_executable(bench_fuzz_decode bench_fuzz_decode.cpp)
  target_link_libraries(bench_fuzz_decode PRIVATE glint_lcmtypes glint_fuzz_cases benchmark::benchmark)
endif()

# A new count without a declared maximum stops the build and names it.
add_test(NAME lcmtypes.GeneratorRefusesACountWithoutMaximum
         COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/lcmtypes/gen_checks.py
                 ${CMAKE_CURRENT_BINARY_DIR}/unbounded_checks.hpp ${PROJECT_SOURCE_DIR}/lcmtypes/limits.yaml
                 ${CMAKE_CURRENT_SOURCE_DIR}/data/unbounded_t.lcm)
set_tests_properties(lcmtypes.GeneratorRefusesACountWithoutMaximum PROPERTIES
                     PASS_REGULAR_EXPRESSION "unbounded_t: the count num_items has no maximum")
