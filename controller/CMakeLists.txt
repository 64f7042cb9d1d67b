# controller/: the formation controller library (library.cmake) and the glint-controller process.
include(${CMAKE_CURRENT_SOURCE_DIR}/library.cmake)

# The controller node: glint messages in and out, no transport (used live and in glint-replay).
add_library(glint_controller_node STATIC controller_node.cpp)
target_link_libraries(glint_controller_node PUBLIC glint_controller glint_lcmtypes)

add_executable(glint-controller controller_main.cpp)
target_link_libraries(glint-controller PRIVATE glint_runtime glint_controller_node)
