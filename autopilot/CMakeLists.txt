# autopilot/: the edge between glint and a flight controller. glint_mavlink: the MAVLink codec
# written from the protocol's specification (messages, framing, signing, the stream parser; no
# LCM). glint_autopilot: the bridge's logic and the emulated autopilot the simulator stands
# behind (plain C++ on structs and bytes, no LCM), the links (UDP, serial). glint-mavlink: the
# bridge process per aircraft.
add_library(glint_mavlink STATIC mavlink_codec.cpp)
glint_room(glint_mavlink autopilot)
target_link_libraries(glint_mavlink PRIVATE OpenSSL::Crypto)

# The bridge's logic (telemetry, clock mapping, the rules) and the links; the emulated autopilot.
set(GLINT_AUTOPILOT_SOURCES telemetry.cpp bridge.cpp link.cpp)
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/emulated_autopilot.cpp)
  list(APPEND GLINT_AUTOPILOT_SOURCES emulated_autopilot.cpp)
endif()
add_library(glint_autopilot STATIC ${GLINT_AUTOPILOT_SOURCES})
glint_room(glint_autopilot autopilot)
target_link_libraries(glint_autopilot PUBLIC glint_mavlink glint_sanity glint_serial PRIVATE glint_geometry)

# glint-mavlink as an object on a Bus (tests run it in process), and the process.
add_library(glint_autopilot_process STATIC bridge_process.cpp)
target_link_libraries(glint_autopilot_process PUBLIC glint_autopilot glint_runtime glint_sanity_messages)
add_executable(glint-mavlink mavlink_main.cpp)
target_link_libraries(glint-mavlink PRIVATE glint_autopilot_process)
