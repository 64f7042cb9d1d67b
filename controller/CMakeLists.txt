# controller/: the formation controller library (library.cmake) and the glint-controller process.
include(${CMAKE_CURRENT_SOURCE_DIR}/library.cmake)

add_executable(glint-controller controller_main.cpp)
target_link_libraries(glint-controller PRIVATE glint_runtime glint_controller)
