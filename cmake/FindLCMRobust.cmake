# Find LCM: a CMake config package first (LCM >= 1.4 installs one, e.g. built from source),
# then plain headers + library (Debian's 1.3.1 ships no config and its lcm.pc needs glib's
# -dev package, which the headers do not). Provides the imported target glint::lcm and
# LCM_GEN_EXECUTABLE, LCM_JAR.
find_package(lcm CONFIG QUIET)
if(TARGET lcm::lcm)
  add_library(glint::lcm INTERFACE IMPORTED)
  set_target_properties(glint::lcm PROPERTIES INTERFACE_LINK_LIBRARIES lcm::lcm)
  message(STATUS "LCM: config package ${lcm_DIR}")
else()
  find_path(LCM_INCLUDE_DIR lcm/lcm-cpp.hpp)
  find_library(LCM_LIBRARY lcm)
  if(NOT LCM_INCLUDE_DIR OR NOT LCM_LIBRARY)
    message(FATAL_ERROR "LCM not found: install liblcm-dev liblcm-bin liblcm-java (./scripts/setup does)")
  endif()
  add_library(glint::lcm UNKNOWN IMPORTED)
  set_target_properties(glint::lcm PROPERTIES
    IMPORTED_LOCATION "${LCM_LIBRARY}"
    INTERFACE_INCLUDE_DIRECTORIES "${LCM_INCLUDE_DIR}")
  message(STATUS "LCM: ${LCM_LIBRARY} (headers ${LCM_INCLUDE_DIR})")
endif()
find_program(LCM_GEN_EXECUTABLE lcm-gen REQUIRED)
find_file(LCM_JAR lcm.jar PATHS /usr/share/java /usr/local/share/java PATH_SUFFIXES lcm)
