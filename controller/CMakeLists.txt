# controller/: the formation controller (glint_controller, Eigen only), the controller node
# (glint messages in and out, no transport) and the glint-controller process.
add_library(glint_controller STATIC formation_controller.cpp lost_contact.cpp)
glint_room(glint_controller controller)
target_link_libraries(glint_controller PUBLIC glint_geometry Eigen3::Eigen)

add_library(glint_controller_node STATIC controller_node.cpp)
target_link_libraries(glint_controller_node PUBLIC glint_controller glint_lcmtypes glint_sanity_messages)

# The process object: the node on a bus (live or log), with its options.
add_library(glint_controller_process STATIC controller_process.cpp)
target_link_libraries(glint_controller_process PUBLIC glint_controller_node glint_runtime)

add_executable(glint-controller controller_main.cpp)
target_link_libraries(glint-controller PRIVATE glint_controller_process)
