# Tests: one folder per module, each with its own CMakeLists.txt.
foreach(module support lcmtypes runtime sanity geometry estimator vision controller autopilot uwb recorder export sim agents importers swarm view wiring install python)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/CMakeLists.txt)
    add_subdirectory(${module})
  endif()
endforeach()

# House rule: no function in the non-test code longer than 120 lines.
find_package(Python3 COMPONENTS Interpreter)
if(Python3_Interpreter_FOUND)
  add_test(NAME style.FunctionLengths
           COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/scripts/function_lengths.py --max 120
                   agents estimator vision controller sim swarm runtime geometry importers autopilot uwb export view
           WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  # Every path a source comment names (room/file.ext) exists: comments follow moves.
  add_test(NAME style.CommentPathsExist
           COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/scripts/comment_paths.py ${PROJECT_SOURCE_DIR})
endif()
