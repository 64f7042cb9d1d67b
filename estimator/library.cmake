# glint estimator library (UWB trilateration, relative pose estimator, EKF baseline, reflection
# estimator, marker baseline) and its CLI
# tools. Included by estimator/CMakeLists.txt. No LCM, no OpenCV here.
add_library(glint_estimator STATIC
  ${CMAKE_CURRENT_LIST_DIR}/range_qcqp.cpp
  ${CMAKE_CURRENT_LIST_DIR}/trilateration.cpp
  ${CMAKE_CURRENT_LIST_DIR}/aml_pose_estimator.cpp
  ${CMAKE_CURRENT_LIST_DIR}/ekf_pose_estimator.cpp
  ${CMAKE_CURRENT_LIST_DIR}/csv_io.cpp)
target_include_directories(glint_estimator PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(glint_estimator PUBLIC Eigen3::Eigen)

add_executable(glint-trilaterate ${CMAKE_CURRENT_LIST_DIR}/tools/trilaterate_main.cpp)
target_link_libraries(glint-trilaterate PRIVATE glint_estimator CLI11::CLI11)

add_executable(glint-pose ${CMAKE_CURRENT_LIST_DIR}/tools/pose_main.cpp)
target_link_libraries(glint-pose PRIVATE glint_estimator CLI11::CLI11)

# Reflection estimator (paper 000) and the marker-spacing baseline: bearings in, no camera model,
# so glint_estimator stays free of glint_vision; only the pixel tool links it.
target_sources(glint_estimator PRIVATE
  ${CMAKE_CURRENT_LIST_DIR}/reflection.cpp
  ${CMAKE_CURRENT_LIST_DIR}/marker_baseline.cpp)

add_executable(glint-reflect ${CMAKE_CURRENT_LIST_DIR}/tools/reflect_main.cpp)
target_link_libraries(glint-reflect PRIVATE glint_estimator glint_vision CLI11::CLI11)
