# sim/: the world simulator (dynamics, UWB ranging, odometry, truth, scenarios), the rendered UV
# camera (glint_sim, no LCM) and the glint-sim process; the simulated camera source of the agent
# (glint_sim_camera) and glint-sim-agent, the agent that sees through it.
add_library(glint_sim STATIC
  scenario.cpp
  world.cpp
  ranging_schedule.cpp
  camera_renderer.cpp
  camera_capture.cpp)
glint_room(glint_sim sim)
target_compile_definitions(glint_sim PUBLIC GLINT_DEFAULT_CONFIG_DIR="${CMAKE_SOURCE_DIR}/config")
# glint_cli: header-only, no LCM (runtime/data_dir.hpp: the data found relative to the install prefix).
target_link_libraries(glint_sim PUBLIC glint_geometry glint_vision glint_cli Eigen3::Eigen yaml-cpp ${OpenCV_LIBS})

# The aircraft behind emulated autopilots (a scenario's autopilot:): the sim room may use the
# autopilot room (glint_autopilot: the emulator and the links); the autopilot room never sees sim/.
add_library(glint_sim_autopilot STATIC emulated_fleet.cpp)
target_link_libraries(glint_sim_autopilot PUBLIC glint_sim glint_autopilot)

# The aircraft's UWB radios as emulated Nooploop LinkTracks (a scenario's uwb: {device: linktrack}):
# the sim room may use the uwb room (glint_linktrack: the NodeFrame2 encoder); pseudo-terminals.
add_library(glint_sim_uwb STATIC emulated_linktrack.cpp linktrack_pty.cpp)
target_link_libraries(glint_sim_uwb PUBLIC glint_sim glint_linktrack)

add_executable(glint-sim sim_main.cpp)
target_link_libraries(glint-sim PRIVATE glint_runtime glint_sim glint_sim_autopilot glint_sim_uwb glint_autopilot glint_sanity_messages)

add_library(glint_sim_camera STATIC simulated_camera.cpp)
target_link_libraries(glint_sim_camera PUBLIC glint_sim glint_agent)

add_executable(glint-sim-agent sim_agent_main.cpp)
target_link_libraries(glint-sim-agent PRIVATE glint_sim_camera)
