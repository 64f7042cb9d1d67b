# glint_vision: OCamCalib camera model, camera frames, blob detection, blink-code ids.
file(GLOB GLINT_VISION_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_LIST_DIR}/*.cpp)
add_library(glint_vision STATIC ${GLINT_VISION_SOURCES})
target_include_directories(glint_vision PUBLIC ${CMAKE_SOURCE_DIR} ${OpenCV_INCLUDE_DIRS})
target_link_libraries(glint_vision PUBLIC Eigen3::Eigen ${OpenCV_LIBS})

add_executable(glint-ocam ${CMAKE_CURRENT_LIST_DIR}/tools/glint_ocam.cpp)
target_link_libraries(glint-ocam PRIVATE glint_vision CLI11::CLI11)

add_executable(glint-detect ${CMAKE_CURRENT_LIST_DIR}/tools/glint_detect.cpp)
target_link_libraries(glint-detect PRIVATE glint_vision CLI11::CLI11)
