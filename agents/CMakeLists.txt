# agents/: the onboard front end process.
add_executable(glint-agent agent_main.cpp)
target_link_libraries(glint-agent PRIVATE glint_runtime)
