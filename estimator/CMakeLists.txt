# estimator/: UWB trilateration, the relative pose estimator, the EKF baseline (library.cmake),
# and the glint-estimator process around them.
include(${CMAKE_CURRENT_SOURCE_DIR}/library.cmake OPTIONAL)
add_executable(glint-estimator estimator_main.cpp)
target_link_libraries(glint-estimator PRIVATE glint_runtime)
