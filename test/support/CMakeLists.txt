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
