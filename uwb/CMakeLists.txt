# uwb/: the edge between glint and a UWB ranging module. glint_linktrack: the Nooploop LinkTrack
# serial protocol (NLink NodeFrame2/3), written from the vendor's documentation: decoding,
# encoding (the simulator's emulated LinkTrack, the tests) and the resynchronising stream parser.
# Plain C++, no LCM; it uses only the bounds table (sanity/) for its range check.
add_library(glint_linktrack STATIC linktrack.cpp)
glint_room(glint_linktrack uwb)
target_link_libraries(glint_linktrack PUBLIC glint_sanity)

# The driver's logic (plain C++, no LCM): frames to ranges, the module's clock onto the bus clock,
# the node map, refusals and per-node signal statistics; and where the bytes come from (a raw
# serial device or pseudo-terminal, a capture file at its own pace).
add_library(glint_uwb_driver STATIC uwb_driver.cpp uwb_source.cpp)
glint_room(glint_uwb_driver uwb)
target_link_libraries(glint_uwb_driver PUBLIC glint_linktrack glint_sanity glint_serial)

# glint-uwb as an object on a Bus (UWB_RANGE, STATUS_UWB_<I>), and the process.
add_library(glint_uwb_process STATIC uwb_process.cpp)
target_link_libraries(glint_uwb_process PUBLIC glint_uwb_driver glint_runtime glint_sanity_messages)
add_executable(glint-uwb uwb_main.cpp)
target_link_libraries(glint-uwb PRIVATE glint_uwb_process)

# The antenna-delay calibration of one pair at a known distance (plain C++, no LCM: the robust
# bias, its CI, the checks; a capture file's ranges through the parser), and glint-uwb-calibrate
# (from a glint log's UWB_RANGE or a raw LinkTrack capture). docs/uwb.md.
add_library(glint_uwb_calibration STATIC antenna_calibration.cpp)
glint_room(glint_uwb_calibration uwb)
target_link_libraries(glint_uwb_calibration PUBLIC glint_linktrack)
add_executable(glint-uwb-calibrate calibrate_main.cpp)
target_link_libraries(glint-uwb-calibrate PRIVATE glint_uwb_calibration glint_runtime glint_lcmtypes glint_cli)
