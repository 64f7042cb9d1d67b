# lcmtypes/: the message set (package glint) only: generated C++ headers, Java classes and the
# types jar for lcm-spy. The bus and the process runtime are in runtime/.
file(GLOB GLINT_LCM_FILES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.lcm)
set(GLINT_LCM_CPP_DIR ${CMAKE_CURRENT_BINARY_DIR}/cpp)
set(GLINT_LCM_JAVA_DIR ${CMAKE_CURRENT_BINARY_DIR}/java)

set(GLINT_LCM_HEADERS)
set(GLINT_LCM_JAVA_SOURCES)
foreach(lcm_file ${GLINT_LCM_FILES})
  get_filename_component(type_name ${lcm_file} NAME_WE)
  list(APPEND GLINT_LCM_HEADERS ${GLINT_LCM_CPP_DIR}/glint/${type_name}.hpp)
  list(APPEND GLINT_LCM_JAVA_SOURCES ${GLINT_LCM_JAVA_DIR}/glint/${type_name}.java)
endforeach()

# Regenerated whenever any .lcm file changes.
add_custom_command(
  OUTPUT ${GLINT_LCM_HEADERS}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${GLINT_LCM_CPP_DIR}
  COMMAND ${LCM_GEN_EXECUTABLE} --cpp --cpp-std c++11 --cpp-hpath ${GLINT_LCM_CPP_DIR} ${GLINT_LCM_FILES}
  DEPENDS ${GLINT_LCM_FILES}
  COMMENT "lcm-gen: C++ headers"
  VERBATIM)

# The pre-decode checkers (lcmtypes/check.hpp), generated from the same .lcm files and the
# maxima in limits.yaml, so a new type or field is covered by the next build.
find_package(Python3 REQUIRED COMPONENTS Interpreter)
set(GLINT_LCM_CHECKS ${GLINT_LCM_CPP_DIR}/glint/encoded_checks.hpp)
add_custom_command(
  OUTPUT ${GLINT_LCM_CHECKS}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${GLINT_LCM_CPP_DIR}/glint
  COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/gen_checks.py ${GLINT_LCM_CHECKS}
          ${CMAKE_CURRENT_SOURCE_DIR}/limits.yaml ${GLINT_LCM_FILES}
  DEPENDS ${GLINT_LCM_FILES} ${CMAKE_CURRENT_SOURCE_DIR}/gen_checks.py ${CMAKE_CURRENT_SOURCE_DIR}/limits.yaml
  COMMENT "gen_checks.py: pre-decode checkers"
  VERBATIM)
add_custom_target(glint_lcmtypes_cpp DEPENDS ${GLINT_LCM_HEADERS} ${GLINT_LCM_CHECKS})

# Python classes (lcm-gen -p: they import nothing but struct, so decode() needs no LCM Python
# module) for python/glint_log, with the .lcm files and limits.yaml beside them in
# glint/definitions/: glint_log's pre-decode check walks the same layouts and maxima as
# check.hpp. The folder is wiped first because lcm-gen -p appends to an existing __init__.py.
set(GLINT_LCM_PY_DIR ${CMAKE_CURRENT_BINARY_DIR}/python)
set(GLINT_LCM_PY_DEFS ${GLINT_LCM_PY_DIR}/glint/definitions)
set(GLINT_LCM_PY_FILES ${GLINT_LCM_PY_DIR}/glint/__init__.py ${GLINT_LCM_PY_DEFS}/limits.yaml)
foreach(lcm_file ${GLINT_LCM_FILES})
  get_filename_component(type_name ${lcm_file} NAME_WE)
  list(APPEND GLINT_LCM_PY_FILES ${GLINT_LCM_PY_DIR}/glint/${type_name}.py ${GLINT_LCM_PY_DEFS}/${type_name}.lcm)
endforeach()
add_custom_command(
  OUTPUT ${GLINT_LCM_PY_FILES}
  COMMAND ${CMAKE_COMMAND} -E remove_directory ${GLINT_LCM_PY_DIR}/glint
  COMMAND ${CMAKE_COMMAND} -E make_directory ${GLINT_LCM_PY_DEFS}
  COMMAND ${LCM_GEN_EXECUTABLE} --python --ppath ${GLINT_LCM_PY_DIR} ${GLINT_LCM_FILES}
  COMMAND ${CMAKE_COMMAND} -E copy ${GLINT_LCM_FILES} ${CMAKE_CURRENT_SOURCE_DIR}/limits.yaml ${GLINT_LCM_PY_DEFS}
  DEPENDS ${GLINT_LCM_FILES} ${CMAKE_CURRENT_SOURCE_DIR}/limits.yaml
  COMMENT "lcm-gen: Python classes"
  VERBATIM)
add_custom_target(glint_lcmtypes_python ALL DEPENDS ${GLINT_LCM_PY_FILES})
set(GLINT_LCM_PYTHON_DIR ${GLINT_LCM_PY_DIR} CACHE INTERNAL "generated Python message classes (package glint)")

# Installed side by side: share/glint/python/{glint,glint_log}, one folder for PYTHONPATH.
include(GNUInstallDirs)
install(DIRECTORY ${GLINT_LCM_PY_DIR}/glint DESTINATION ${CMAKE_INSTALL_DATADIR}/glint/python COMPONENT runtime
        PATTERN __pycache__ EXCLUDE)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/python/glint_log DESTINATION ${CMAKE_INSTALL_DATADIR}/glint/python
        COMPONENT runtime PATTERN __pycache__ EXCLUDE)

add_library(glint_lcmtypes INTERFACE)
add_dependencies(glint_lcmtypes glint_lcmtypes_cpp)
target_include_directories(glint_lcmtypes INTERFACE $<BUILD_INTERFACE:${GLINT_LCM_CPP_DIR}> $<INSTALL_INTERFACE:include>)
glint_room(glint_lcmtypes lcmtypes)  # lcmtypes/check.hpp
target_link_libraries(glint_lcmtypes INTERFACE glint::lcm)
# GCC 12 miscompiles lcm_coretypes.h float/double decoding under strict aliasing (docs/lcm.md).
target_compile_options(glint_lcmtypes INTERFACE -fno-strict-aliasing)

# Java classes and the types jar for lcm-spy.
if(Java_FOUND AND LCM_JAR)
  include(UseJava)
  add_custom_command(
    OUTPUT ${GLINT_LCM_JAVA_SOURCES}
    COMMAND ${CMAKE_COMMAND} -E make_directory ${GLINT_LCM_JAVA_DIR}
    COMMAND ${LCM_GEN_EXECUTABLE} --java --jpath ${GLINT_LCM_JAVA_DIR} ${GLINT_LCM_FILES}
    DEPENDS ${GLINT_LCM_FILES}
    COMMENT "lcm-gen: Java classes"
    VERBATIM)
  add_jar(glint_types_jar
    SOURCES ${GLINT_LCM_JAVA_SOURCES}
    INCLUDE_JARS ${LCM_JAR}
    OUTPUT_NAME glint_types
    OUTPUT_DIR ${CMAKE_BINARY_DIR}/share/java)
  set(GLINT_TYPES_JAR ${CMAKE_BINARY_DIR}/share/java/glint_types.jar CACHE INTERNAL "")
else()
  message(WARNING "Java or lcm.jar missing: the lcm-spy types jar is not built")
endif()
