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

# The layers inside one room, lowest first (e.g. estimator: algorithms -> localizer -> node ->
# process): a library may include its own headers and those of the layers below, never one above.
# All of a room's libraries share its include root, so the compiler cannot refuse it; the
# configuration does (cmake/check_layers.py), naming each upward include.
function(glint_layers room)
  set(manifest ${CMAKE_BINARY_DIR}/layers/${room}.txt)
  set(text "")
  foreach(target ${ARGN})
    get_target_property(sources ${target} SOURCES)
    string(APPEND text "${target}\t${sources}\n")
  endforeach()
  file(WRITE ${manifest} "${text}")
  find_package(Python3 REQUIRED COMPONENTS Interpreter)
  execute_process(COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/cmake/check_layers.py ${PROJECT_SOURCE_DIR} ${room} ${manifest}
                  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE out)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "${out}")
  endif()
endfunction()
