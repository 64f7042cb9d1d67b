# sanity/: what a message may say, checked where it is received. Two header-only libraries:
#  - glint_sanity: the time gate (per-source message-time checks) and the table of physical
#    bounds; plain C++, no LCM, so algorithm code and the CSV tools share it.
#  - glint_sanity_messages: the bounds applied to every glint message type (links lcmtypes).
add_library(glint_sanity INTERFACE)
glint_room(glint_sanity sanity)

add_library(glint_sanity_messages INTERFACE)
target_link_libraries(glint_sanity_messages INTERFACE glint_sanity glint_lcmtypes)
