# glint_test_support: where the tests find their data (test_data.hpp). Link it to get the include
# directory and the compile definitions; the locations are decided here and nowhere else.
#   GLINT_TEST_DATA_DIR   test/data: real data copied into glint with its licence (always there)
#   GLINT_SHARED_DIR      default of the team's shared folder, whose data/ holds what glint may
#                         not redistribute; the environment variable of the same name overrides it
#   GLINT_TEST_SOURCE_DIR the source tree (for config/)
set(GLINT_SHARED_DIR "${PROJECT_SOURCE_DIR}/../shared" CACHE PATH
    "Folder holding data/ with the non-redistributable test data (env GLINT_SHARED_DIR overrides it)")
add_library(glint_test_support INTERFACE)
target_include_directories(glint_test_support INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(glint_test_support INTERFACE
  GLINT_TEST_DATA_DIR="${PROJECT_SOURCE_DIR}/test/data"
  GLINT_SHARED_DIR="${GLINT_SHARED_DIR}"
  GLINT_TEST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# The copied data sets are there and have the columns their READMEs describe.
add_executable(test_support test_test_data.cpp)
target_link_libraries(test_support PRIVATE glint_test_support GTest::gtest_main)
gtest_discover_tests(test_support TEST_PREFIX "support." DISCOVERY_TIMEOUT 30)

# The layers inside a room (cmake/check_layers.py, run by glint_layers() at configuration): the
# estimator's four libraries checked again at test time (an include edited after configuring),
# and a fixture whose lower layer includes the upper one refused, naming the include.
find_package(Python3 REQUIRED COMPONENTS Interpreter)
add_test(NAME style.EstimatorLayers
         COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/cmake/check_layers.py ${PROJECT_SOURCE_DIR} estimator
                 ${CMAKE_BINARY_DIR}/layers/estimator.txt)
add_test(NAME style.LayersRefuseAnUpwardInclude
         COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/cmake/check_layers.py ${CMAKE_CURRENT_SOURCE_DIR}/layers fixture
                 ${CMAKE_CURRENT_SOURCE_DIR}/layers/manifest.txt)
set_tests_properties(style.LayersRefuseAnUpwardInclude PROPERTIES
                     PASS_REGULAR_EXPRESSION "fixture/low.hpp \\(layer fixture_low\\) includes fixture/high.hpp")
