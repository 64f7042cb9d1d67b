# export/: glint logs in other formats. glint_mcap: the MCAP writer (plain C++, zlib's CRC32,
# libzstd's compression);
# glint_export: the JSON codecs generated from lcmtypes/*.lcm (export/gen_json.py, as the
# pre-decode checkers are) and the log -> MCAP conversion; glint-export the tool.
find_package(ZLIB REQUIRED)
find_package(Python3 REQUIRED COMPONENTS Interpreter)
add_library(glint_mcap STATIC mcap_writer.cpp)
glint_room(glint_mcap export)
find_library(GLINT_ZSTD_LIBRARY zstd REQUIRED)  # libzstd-dev: no CMake package in bookworm
target_link_libraries(glint_mcap PRIVATE ZLIB::ZLIB ${GLINT_ZSTD_LIBRARY})

file(GLOB GLINT_EXPORT_LCM_FILES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/lcmtypes/*.lcm)
set(GLINT_JSON_CODEC ${CMAKE_CURRENT_BINARY_DIR}/generated/export/json_codec.hpp)
add_custom_command(
  OUTPUT ${GLINT_JSON_CODEC}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${CMAKE_CURRENT_BINARY_DIR}/generated/export
  COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/gen_json.py ${GLINT_JSON_CODEC} ${GLINT_EXPORT_LCM_FILES}
  DEPENDS ${GLINT_EXPORT_LCM_FILES} ${CMAKE_CURRENT_SOURCE_DIR}/gen_json.py ${PROJECT_SOURCE_DIR}/lcmtypes/gen_checks.py
  COMMENT "gen_json.py: JSON codecs and schemas"
  VERBATIM)
add_custom_target(glint_json_codec DEPENDS ${GLINT_JSON_CODEC})

add_library(glint_export STATIC mcap_export.cpp foxglove_scene.cpp ${GLINT_JSON_CODEC})
glint_room(glint_export export)
target_include_directories(glint_export PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_BINARY_DIR}/generated>)
add_dependencies(glint_export glint_json_codec)
target_link_libraries(glint_export PUBLIC glint_mcap glint_runtime glint_lcmtypes Eigen3::Eigen)

add_executable(glint-export export_main.cpp)
target_link_libraries(glint-export PRIVATE glint_export glint_cli)
