# importers/: public UWB datasets into glint logs. glint_importers: the plain-C++ parsers (TIERS,
# MILUV: CSV and tags.yaml into the Dataset structs; Eigen, yaml-cpp, no LCM); glint_import_log:
# a Dataset as the messages the robots' agents would have broadcast (the agents' own
# AgentStateBuilder), in an LCM log; glint-import, the thin tool.

add_library(glint_importers STATIC csv_table.cpp tiers.cpp miluv.cpp)
glint_room(glint_importers importers)
target_link_libraries(glint_importers PUBLIC Eigen3::Eigen PRIVATE yaml-cpp)

add_library(glint_import_log STATIC dataset_log.cpp)
glint_room(glint_import_log importers)
target_link_libraries(glint_import_log PUBLIC glint_importers glint_agent glint_runtime glint_lcmtypes)

# MAVLink telemetry (a .tlog or a raw capture) as the live bridge's ODOM_<i>, by the bridge's code.
add_library(glint_import_mavlink STATIC mavlink_log.cpp)
glint_room(glint_import_mavlink importers)
target_link_libraries(glint_import_mavlink PUBLIC glint_autopilot glint_runtime glint_sanity_messages glint_lcmtypes)

add_executable(glint-import tools/import_main.cpp)
target_link_libraries(glint-import PRIVATE glint_import_log glint_import_mavlink CLI11::CLI11)
