# cmake -DBUILD_DIR=... -DWORK_DIR=... -DCONSUMER_DIR=... -P check_install.cmake
# Installs the build into a prefix, moves the prefix elsewhere (the data must be found relative
# to the binaries, not where they were installed or built), then: an installed process finds its
# scenario under the moved prefix and runs it; a consumer project configures with
# find_package(glint) against the moved prefix, builds and runs.
file(REMOVE_RECURSE ${WORK_DIR})
set(prefix ${WORK_DIR}/installed)
set(moved ${WORK_DIR}/moved)
execute_process(COMMAND ${CMAKE_COMMAND} --install ${BUILD_DIR} --prefix ${prefix}
                RESULT_VARIABLE rc OUTPUT_QUIET ERROR_VARIABLE err)
if(rc)
  message(FATAL_ERROR "cmake --install failed: ${err}")
endif()
file(RENAME ${prefix} ${moved})
foreach(f bin/glint-launch bin/glint-sim bin/glint-estimator bin/glint-eval share/glint/config/scenarios/formation-converge.yaml
          share/glint/config/cameras/calib_results_bf_uv_fe.txt share/glint/scripts/plot_run.py include/glint/uwb_range_t.hpp
          include/runtime/bus.hpp lib/cmake/glint/glintConfig.cmake)
  if(NOT EXISTS ${moved}/${f})
    message(FATAL_ERROR "not installed: ${f}")
  endif()
endforeach()

# A scenario by name resolves under the moved prefix (the error names the path it tried) ...
set(ENV{GLINT_CONFIG_DIR} "")
execute_process(COMMAND ${moved}/bin/glint-sim --scenario no-such-scenario --lcm-url memq://
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err TIMEOUT 20)
string(FIND "${out}${err}" "${moved}/share/glint/config/scenarios/no-such-scenario.yaml" at)
if(rc EQUAL 0 OR at EQUAL -1)
  message(FATAL_ERROR "glint-sim did not look under the moved prefix (exit ${rc}): ${out}${err}")
endif()
# ... and a real one runs to its end there.
execute_process(COMMAND ${moved}/bin/glint-sim --scenario formation-converge --duration 0.5 --speed 20 --lcm-url memq://
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err TIMEOUT 30)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "installed glint-sim failed (exit ${rc}): ${out}${err}")
endif()

execute_process(COMMAND ${CMAKE_COMMAND} -S ${CONSUMER_DIR} -B ${WORK_DIR}/consumer -DCMAKE_BUILD_TYPE=Release
                        -DCMAKE_PREFIX_PATH=${moved}
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(rc)
  message(FATAL_ERROR "find_package(glint) failed: ${out}${err}")
endif()
execute_process(COMMAND ${CMAKE_COMMAND} --build ${WORK_DIR}/consumer RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(rc)
  message(FATAL_ERROR "the consumer did not build: ${out}${err}")
endif()
execute_process(COMMAND ${WORK_DIR}/consumer/consumer RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err TIMEOUT 20)
message(STATUS "consumer: ${out}")
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "the consumer failed (exit ${rc}): ${out}${err}")
endif()
file(REMOVE_RECURSE ${WORK_DIR})
