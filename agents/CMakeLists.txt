# agents/: the onboard front end process, and its simulated camera back end (camera_front_end:
# renderer + detector, no LCM transport).
add_library(glint_camera_front_end STATIC camera_front_end.cpp)
glint_room(glint_camera_front_end agents)
target_link_libraries(glint_camera_front_end PUBLIC glint_sim glint_vision glint_lcmtypes)

add_executable(glint-agent agent_main.cpp)
target_link_libraries(glint-agent PRIVATE glint_runtime glint_camera_front_end)
