# python/glint_log against the C++ reader, and python/examples/relative_error.py against glint-eval.
# log_dump (built only here) prints what runtime::LogReader and the checked decoders make of a log;
# the unittest modules compare the Python reader with it on crafted, cut-off, corrupted and
# fuzzed logs and on a real dataset run through glint-import and glint-replay.

# A Python 3 with numpy and pandas (Debian's /usr/bin/python3 with python3-pandas; a pyenv or
# venv python3 on PATH often lacks them); without pandas the DataFrame tests are skipped.
set(GLINT_TEST_PYTHON "")
foreach(candidate $ENV{GLINT_PYTHON} /usr/bin/python3 ${Python3_EXECUTABLE})
  if(candidate AND NOT GLINT_TEST_PYTHON)
    execute_process(COMMAND ${candidate} -c "import numpy, pandas" RESULT_VARIABLE rc OUTPUT_QUIET ERROR_QUIET)
    if(rc EQUAL 0)
      set(GLINT_TEST_PYTHON ${candidate})
    endif()
  endif()
endforeach()
if(NOT GLINT_TEST_PYTHON)
  find_package(Python3 COMPONENTS Interpreter)
  if(NOT Python3_Interpreter_FOUND)
    message(WARNING "no python3: the Python log tests are not registered")
    return()
  endif()
  set(GLINT_TEST_PYTHON ${Python3_EXECUTABLE})
  message(WARNING "no python3 with pandas (apt-get install python3-pandas): the DataFrame tests will be skipped")
endif()

find_package(nlohmann_json 3 REQUIRED)
add_executable(log_dump ${CMAKE_CURRENT_LIST_DIR}/log_dump.cpp)
target_link_libraries(log_dump PRIVATE glint_runtime glint_lcmtypes nlohmann_json::nlohmann_json)
set_target_properties(log_dump PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
add_dependencies(log_dump glint_lcmtypes_python)

set(GLINT_PY_ENV
    "PYTHONPATH=${PROJECT_SOURCE_DIR}/python:${GLINT_LCM_PYTHON_DIR}"
    "GLINT_PYTHON_TYPES=${GLINT_LCM_PYTHON_DIR}"
    "GLINT_LOG_DUMP=$<TARGET_FILE:log_dump>"
    "GLINT_BIN_DIR=${CMAKE_RUNTIME_OUTPUT_DIRECTORY}"
    "GLINT_TEST_DATA=${PROJECT_SOURCE_DIR}/test/data"
    "GLINT_EXAMPLE=${PROJECT_SOURCE_DIR}/python/examples/relative_error.py"
    "PYTHONDONTWRITEBYTECODE=1")

add_test(NAME python.ReaderMatchesCppReader
         COMMAND ${GLINT_TEST_PYTHON} -m unittest -v test_reader
         WORKING_DIRECTORY ${CMAKE_CURRENT_LIST_DIR})
set_tests_properties(python.ReaderMatchesCppReader PROPERTIES ENVIRONMENT "${GLINT_PY_ENV}" TIMEOUT 300)

add_test(NAME python.DataFrames
         COMMAND ${GLINT_TEST_PYTHON} -m unittest -v test_frames
         WORKING_DIRECTORY ${CMAKE_CURRENT_LIST_DIR})
set_tests_properties(python.DataFrames PROPERTIES ENVIRONMENT "${GLINT_PY_ENV}" TIMEOUT 120)

add_test(NAME python.RelativeErrorMatchesGlintEval
         COMMAND ${GLINT_TEST_PYTHON} -m unittest -v test_relative_error
         WORKING_DIRECTORY ${CMAKE_CURRENT_LIST_DIR})
set_tests_properties(python.RelativeErrorMatchesGlintEval PROPERTIES ENVIRONMENT "${GLINT_PY_ENV}" TIMEOUT 300)

# The tools the tests run (the dataset pipeline, glint-eval), built with the tests.
foreach(tool glint-import glint-replay glint-eval)
  if(TARGET ${tool})
    add_dependencies(log_dump ${tool})
  endif()
endforeach()
