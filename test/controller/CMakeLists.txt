add_executable(test_controller test_formation_controller.cpp test_closed_loop.cpp test_controller_node.cpp
  test_lost_contact.cpp)
# glint_sim: the closed-loop test flies the controller in the simulated world.
target_link_libraries(test_controller PRIVATE glint_controller glint_controller_node glint_sim GTest::gtest_main)
target_compile_definitions(test_controller PRIVATE GLINT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(test_controller)
