# vision/: the algorithm library (library.cmake) and its process.
include(${CMAKE_CURRENT_SOURCE_DIR}/library.cmake OPTIONAL)
