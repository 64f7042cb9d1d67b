# Tests: one folder per module, each with its own CMakeLists.txt.
foreach(module support lcmtypes runtime sanity estimator vision controller sim agents swarm wiring)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/CMakeLists.txt)
    add_subdirectory(${module})
  endif()
endforeach()
