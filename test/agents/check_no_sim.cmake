# cmake -DLINK_TXT=<link.txt> -P check_no_sim.cmake: fails when the link line names the simulator.
file(READ ${LINK_TXT} line)
if(line MATCHES "glint_sim")
  message(FATAL_ERROR "${LINK_TXT} links the simulator:\n${line}")
endif()
if(NOT line MATCHES "libglint_agent")
  message(FATAL_ERROR "${LINK_TXT} does not link glint_agent:\n${line}")
endif()
message(STATUS "no simulator on the link line of ${LINK_TXT}")
