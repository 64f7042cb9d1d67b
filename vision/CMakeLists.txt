# vision/: the camera model (OCamCalib), camera frames, blob detection and blink-code ids
# (glint_vision, Eigen + OpenCV, no LCM), and the pixel tools.
file(GLOB GLINT_VISION_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(glint_vision STATIC ${GLINT_VISION_SOURCES})
glint_room(glint_vision vision)
target_include_directories(glint_vision PUBLIC ${OpenCV_INCLUDE_DIRS})
target_link_libraries(glint_vision PUBLIC glint_geometry Eigen3::Eigen ${OpenCV_LIBS})

add_executable(glint-ocam tools/glint_ocam.cpp)
target_link_libraries(glint-ocam PRIVATE glint_cli glint_vision CLI11::CLI11)

add_executable(glint-detect tools/glint_detect.cpp)
target_link_libraries(glint-detect PRIVATE glint_cli glint_vision CLI11::CLI11)
