# controller/: the algorithm library (library.cmake) and its process.
include(${CMAKE_CURRENT_SOURCE_DIR}/library.cmake OPTIONAL)
add_executable(glint-controller controller_main.cpp)
target_link_libraries(glint-controller PRIVATE glint_runtime)
