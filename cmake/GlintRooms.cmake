# Rooms: every top-level folder is a room, and a target sees a room's headers only when it links
# one of that room's libraries. Each room gets its own include root in the build tree,
# build/rooms/<room>/, holding one symbolic link <room> -> the source folder; the room's libraries
# put that root on their include path (PUBLIC or INTERFACE, so it travels with linking). There is
# no global include path: `#include "sim/world.hpp"` from a target that does not link glint_sim
# fails to compile. Headers are still written by folder: #include "estimator/trilateration.hpp".
function(glint_room target room)
  set(root ${CMAKE_BINARY_DIR}/rooms/${room})
  if(NOT EXISTS ${root}/${room})
    file(MAKE_DIRECTORY ${root})
    file(CREATE_LINK ${CMAKE_SOURCE_DIR}/${room} ${root}/${room} SYMBOLIC)
  endif()
  get_target_property(kind ${target} TYPE)
  # The build tree's root only; an installed library's headers are under PREFIX/include
  # (cmake/GlintInstall.cmake).
  if(kind STREQUAL "INTERFACE_LIBRARY")
    target_include_directories(${target} INTERFACE $<BUILD_INTERFACE:${root}>)
  elseif(kind MATCHES "LIBRARY")
    target_include_directories(${target} PUBLIC $<BUILD_INTERFACE:${root}>)
  else()
    target_include_directories(${target} PRIVATE ${root})  # an executable: its own room only
  endif()
endfunction()
