# estimator/: UWB trilateration, the relative pose estimator, the EKF baseline (library.cmake),
# the per-observer swarm estimator, and the glint-estimator process around them.
include(${CMAKE_CURRENT_SOURCE_DIR}/library.cmake)
target_sources(glint_estimator PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/swarm_estimator.cpp)
target_sources(glint_estimator PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/joint_refiner.cpp)

# The estimator node: glint messages in and out, no transport (used live, in replay, in tests).
add_library(glint_estimator_node STATIC estimator_node.cpp)
target_sources(glint_estimator_node PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/pose_fusion.cpp)  # UWB + reflection fusion (issue 6)
target_link_libraries(glint_estimator_node PUBLIC glint_estimator glint_lcmtypes glint_vision)  # glint_vision: the camera model (onBlobs)

add_executable(glint-estimator estimator_main.cpp)
target_link_libraries(glint-estimator PRIVATE glint_runtime glint_estimator_node)
include(${CMAKE_CURRENT_SOURCE_DIR}/replay.cmake)
