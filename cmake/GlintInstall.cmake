# Installing glint (cmake --install build --prefix P, or the .deb CPack makes):
#   P/bin/glint-*                       the processes and tools
#   P/share/glint/config/               scenarios and camera calibrations (found relative to
#                                       P/bin at run time: runtime/data_dir.hpp)
#   P/share/glint/scripts/              the plot and summary scripts glint-eval runs
#   P/share/java/glint_types.jar        the message types for lcm-spy
#   P/include/glint/*.hpp, lcmtypes/, runtime/   the message types (C++) and the runtime's headers
#   P/lib/libglint_runtime.a, P/lib/cmake/glint/ the exported package: find_package(glint) gives
#                                       glint::lcmtypes (the types) and glint::runtime (the bus)
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

# The systemd units from config/systemd into out_dir, ExecStart pointing into bin_dir.
function(glint_systemd_units out_dir bin_dir)
  set(GLINT_BINDIR ${bin_dir})
  file(GLOB templates ${PROJECT_SOURCE_DIR}/config/systemd/*.service.in)
  foreach(t ${templates})
    get_filename_component(name ${t} NAME)
    string(REGEX REPLACE "\\.in$" "" name ${name})
    configure_file(${t} ${out_dir}/${name} @ONLY)
    # Its drop-in for identities (not active until copied to /etc/systemd/system/NAME.d/).
    string(REGEX REPLACE "@\\.service$" "" PROCESS ${name})
    string(REGEX REPLACE "^glint-" "" kind ${PROCESS})
    string(TOUPPER "GLINT_${kind}_ARGS" ARGS_VAR)
    configure_file(${PROJECT_SOURCE_DIR}/config/systemd/identities.conf.in ${out_dir}-identities/${name}.d/identities.conf @ONLY)
  endforeach()
  file(GLOB targets ${PROJECT_SOURCE_DIR}/config/systemd/*.target)
  foreach(t ${targets})
    configure_file(${t} ${out_dir} COPYONLY)
  endforeach()
endfunction()

set(GLINT_INSTALL_PROGRAMS
  glint-sim glint-sim-agent glint-agent glint-estimator glint-controller
  glint-launch glint-replay glint-eval glint-status
  glint-trilaterate glint-pose glint-reflect glint-ocam glint-detect glint-import
  glint-mavlink glint-uwb glint-uwb-calibrate glint-camera glint-record glint-log-join glint-keys glint-export glint-view)
install(TARGETS ${GLINT_INSTALL_PROGRAMS} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT runtime)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/config/ DESTINATION ${CMAKE_INSTALL_DATADIR}/glint/config COMPONENT runtime
        PATTERN systemd EXCLUDE)

# systemd units for an aircraft (docs/aircraft.md): the templates with the installed binaries'
# folder, into PREFIX/lib/systemd/system (/usr/lib/systemd/system from the .deb).
glint_systemd_units(${CMAKE_BINARY_DIR}/systemd ${CMAKE_INSTALL_FULL_BINDIR})
install(DIRECTORY ${CMAKE_BINARY_DIR}/systemd/ DESTINATION lib/systemd/system COMPONENT runtime)
install(DIRECTORY ${CMAKE_BINARY_DIR}/systemd-identities/ DESTINATION ${CMAKE_INSTALL_DATADIR}/glint/systemd-identities
        COMPONENT runtime)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/view/page/ DESTINATION ${CMAKE_INSTALL_DATADIR}/glint/view COMPONENT runtime)
install(PROGRAMS ${PROJECT_SOURCE_DIR}/scripts/plot_run.py ${PROJECT_SOURCE_DIR}/scripts/print_summary.py
        DESTINATION ${CMAKE_INSTALL_DATADIR}/glint/scripts COMPONENT runtime)
install(FILES ${PROJECT_SOURCE_DIR}/LICENSE ${PROJECT_SOURCE_DIR}/README.md
        DESTINATION ${CMAKE_INSTALL_DOCDIR} COMPONENT runtime)
if(GLINT_TYPES_JAR)
  install(FILES ${GLINT_TYPES_JAR} DESTINATION ${CMAKE_INSTALL_DATADIR}/java COMPONENT runtime)
endif()

# The exported package: the message types and the runtime library with their headers.
set_target_properties(glint_lcmtypes PROPERTIES EXPORT_NAME lcmtypes)
set_target_properties(glint_runtime PROPERTIES EXPORT_NAME runtime)
set_target_properties(glint_cli PROPERTIES EXPORT_NAME cli)
install(TARGETS glint_lcmtypes glint_runtime glint_cli EXPORT glintTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT dev
        INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(DIRECTORY ${CMAKE_BINARY_DIR}/lcmtypes/cpp/glint DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} COMPONENT dev
        FILES_MATCHING PATTERN "*.hpp")
install(FILES ${PROJECT_SOURCE_DIR}/lcmtypes/check.hpp ${PROJECT_SOURCE_DIR}/lcmtypes/encoded_reader.hpp
        DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/lcmtypes COMPONENT dev)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/runtime/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/runtime COMPONENT dev
        FILES_MATCHING PATTERN "*.hpp" PATTERN "tools" EXCLUDE)
install(EXPORT glintTargets NAMESPACE glint:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/glint COMPONENT dev)
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/glintConfig.cmake.in
  ${CMAKE_BINARY_DIR}/cmake/glintConfig.cmake INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/glint)
write_basic_package_version_file(${CMAKE_BINARY_DIR}/cmake/glintConfigVersion.cmake COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_BINARY_DIR}/cmake/glintConfig.cmake ${CMAKE_BINARY_DIR}/cmake/glintConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/glint COMPONENT dev)

# The .deb: `cpack -G DEB` in the build folder (or `cmake --build build --target package`).
# Runtime libraries from dpkg-shlibdeps; lcm-logger (liblcm-bin) records every run. What
# find_package(glint) needs to compile against the headers is suggested, not required.
set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME glint)
set(CPACK_PACKAGE_VENDOR "glint")
set(CPACK_PACKAGE_CONTACT "glint maintainers <glint@localhost>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "relative localization and formation control for UAV swarms over LCM")
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_PACKAGE_DEPENDS "liblcm-bin (>= 1.3.1), iproute2")
set(CPACK_DEBIAN_PACKAGE_RECOMMENDS "python3, python3-matplotlib, python3-numpy")
set(CPACK_DEBIAN_PACKAGE_SUGGESTS "liblcm-dev, liblcm-java, libspdlog-dev, libcli11-dev, libssl-dev, default-jre-headless")
include(CPack)
