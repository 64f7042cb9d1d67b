# glint_sim: the simulator's algorithm library (no LCM). Included by sim/CMakeLists.txt.
# Sources listed by name so that the process's own main in sim/ stays out of the library.
add_library(glint_sim STATIC
  ${CMAKE_CURRENT_LIST_DIR}/scenario.cpp
  ${CMAKE_CURRENT_LIST_DIR}/world.cpp
  ${CMAKE_CURRENT_LIST_DIR}/camera_renderer.cpp)
target_include_directories(glint_sim PUBLIC ${PROJECT_SOURCE_DIR})
# camera_renderer: the rendered UV camera needs the camera model, blink codes and OpenCV.
target_link_libraries(glint_sim PUBLIC Eigen3::Eigen yaml-cpp glint_vision ${OpenCV_LIBS})
