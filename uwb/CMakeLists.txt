# uwb/: the edge between glint and a UWB ranging module. glint_linktrack: the Nooploop LinkTrack
# serial protocol (NLink NodeFrame2/3), written from the vendor's documentation: decoding,
# encoding (the simulator's emulated LinkTrack, the tests) and the resynchronising stream parser.
# Plain C++, no LCM; it uses only the bounds table (sanity/) for its range check.
add_library(glint_linktrack STATIC linktrack.cpp)
glint_room(glint_linktrack uwb)
target_link_libraries(glint_linktrack PUBLIC glint_sanity)
