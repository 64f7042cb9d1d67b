# Installing: cmake --install into a prefix that is then moved; the installed processes find their
# data relative to it; a project outside glint builds against it with find_package(glint).
add_test(NAME install.ConsumerBuildsAgainstMovedPrefix
         COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${CMAKE_BINARY_DIR} -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/work
                 -DCONSUMER_DIR=${CMAKE_CURRENT_SOURCE_DIR}/consumer -P ${CMAKE_CURRENT_SOURCE_DIR}/check_install.cmake)
set_tests_properties(install.ConsumerBuildsAgainstMovedPrefix PROPERTIES TIMEOUT 300)

# The root scripts/deb-hosts installed the .deb into (apt, a bare bookworm): skipped when absent.
add_test(NAME install.DebRootRunsInstalled COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/check_deb_root.sh)
set_tests_properties(install.DebRootRunsInstalled PROPERTIES TIMEOUT 120 SKIP_RETURN_CODE 77 LABELS deb)

# The systemd units (config/systemd): systemd-analyze verify on each, its ExecStart pointing at
# this build's binaries, alone and with its identities drop-in (skipped without systemd).
glint_systemd_units(${CMAKE_CURRENT_BINARY_DIR}/systemd-units ${CMAKE_RUNTIME_OUTPUT_DIRECTORY})
add_test(NAME install.SystemdUnitsVerify
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/check_systemd_units.sh ${CMAKE_CURRENT_BINARY_DIR}/systemd-units
                 ${CMAKE_CURRENT_BINARY_DIR}/systemd-units-identities)
set_tests_properties(install.SystemdUnitsVerify PROPERTIES TIMEOUT 120 SKIP_RETURN_CODE 77)
