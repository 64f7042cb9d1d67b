# agents/: the onboard agent (glint_agent: agent state, camera sources, detector front end, the
# agent process) and glint-agent, whose camera is the aircraft's own. Nothing here links the
# simulator; the simulated camera and glint-sim-agent are in sim/.
add_library(glint_agent STATIC
  agent_process.cpp
  detector_front_end.cpp
  onboard_camera.cpp)
glint_room(glint_agent agents)
target_link_libraries(glint_agent PUBLIC glint_vision glint_lcmtypes glint_runtime glint_sanity_messages)
# The build tree's config folder; installed, PREFIX/share/glint/config (runtime/data_dir.hpp).
target_compile_definitions(glint_agent PRIVATE GLINT_BUILD_TREE_CONFIG_DIR="${CMAKE_SOURCE_DIR}/config")

add_executable(glint-agent agent_main.cpp)
target_link_libraries(glint-agent PRIVATE glint_agent)

# The camera driver (glint-camera): V4L2 / video file / GStreamer through OpenCV's videoio, images on
# CAMERA_<id> or, with --detect, blobs on BLOBS_<id>. Onboard: no simulator.
add_library(glint_camera_driver STATIC camera_driver.cpp)
glint_room(glint_camera_driver agents)
target_link_libraries(glint_camera_driver PUBLIC glint_agent opencv_videoio PRIVATE Threads::Threads)
target_compile_definitions(glint_camera_driver PRIVATE GLINT_BUILD_TREE_CONFIG_DIR="${CMAKE_SOURCE_DIR}/config")

add_executable(glint-camera camera_main.cpp)
target_link_libraries(glint-camera PRIVATE glint_camera_driver)
