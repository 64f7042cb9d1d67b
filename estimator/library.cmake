# glint estimator library (UWB trilateration, relative pose estimator, EKF baseline) and its two CLI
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
