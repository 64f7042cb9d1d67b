# runtime/: the bus (one interface; live LCM and log backends) and the process runtime every
# glint process shares (options, logging, signals, heartbeats, child processes).
# The shared command-line checks (runtime/cli_checks.hpp), header-only: the tools that do not talk
# LCM (glint-detect, glint-trilaterate, ...) link this, not glint_runtime.
add_library(glint_cli INTERFACE)
glint_room(glint_cli runtime)
target_link_libraries(glint_cli INTERFACE CLI11::CLI11)

# The raw serial opener (runtime/serial_port.hpp), header-only, no LCM: the device drivers share it.
add_library(glint_serial INTERFACE)
glint_room(glint_serial runtime)

add_library(glint_runtime STATIC
  bus.cpp
  bus_placement.cpp
  process.cpp
  traffic_table.cpp
  multicast_route.cpp
  log_file.cpp
  log_bus.cpp
  child_process.cpp
  service_notify.cpp
  lcm_url.cpp
  buses_file.cpp
  signing.cpp
  identity.cpp
  fault_injector.cpp)
glint_room(glint_runtime runtime)
target_link_libraries(glint_runtime PUBLIC glint_cli glint_lcmtypes spdlog::spdlog CLI11::CLI11 Threads::Threads)
target_link_libraries(glint_runtime PRIVATE OpenSSL::Crypto yaml-cpp)

add_executable(glint-status tools/status_main.cpp)
target_link_libraries(glint-status PRIVATE glint_runtime)

add_executable(glint-keys tools/keys_main.cpp)
target_link_libraries(glint-keys PRIVATE glint_runtime)
