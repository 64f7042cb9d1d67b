# sim/: the algorithm library (library.cmake) and its process.
include(${CMAKE_CURRENT_SOURCE_DIR}/library.cmake OPTIONAL)
add_executable(glint-sim sim_main.cpp)
target_link_libraries(glint-sim PRIVATE glint_runtime)
