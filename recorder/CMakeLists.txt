# recorder/: glint-record, the bus recorder that never loses a message silently. The writer and
# the kernel's drop count are plain C++ (no LCM); the process records through the runtime's bus.
add_library(glint_recorder STATIC record_writer.cpp socket_drops.cpp log_join.cpp)
glint_room(glint_recorder recorder)
target_link_libraries(glint_recorder PUBLIC glint_runtime Threads::Threads)

find_package(nlohmann_json 3 REQUIRED)
add_executable(glint-record record_main.cpp)
target_link_libraries(glint-record PRIVATE glint_recorder glint_runtime nlohmann_json::nlohmann_json)

add_executable(glint-log-join join_main.cpp)
target_link_libraries(glint-log-join PRIVATE glint_recorder glint_cli CLI11::CLI11)
