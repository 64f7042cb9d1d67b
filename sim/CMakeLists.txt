# sim/: the world simulator library (library.cmake) and the glint-sim process.
include(${CMAKE_CURRENT_SOURCE_DIR}/library.cmake)
target_compile_definitions(glint_sim PUBLIC GLINT_DEFAULT_CONFIG_DIR="${CMAKE_SOURCE_DIR}/config")

add_executable(glint-sim sim_main.cpp)
target_link_libraries(glint-sim PRIVATE glint_runtime glint_sim)

# glint-eval: metrics of a recorded run (eval.cmake).
include(${CMAKE_CURRENT_SOURCE_DIR}/eval.cmake OPTIONAL)

find_package(nlohmann_json 3 REQUIRED)
add_executable(glint-launch tools/launch_main.cpp)
target_link_libraries(glint-launch PRIVATE glint_runtime glint_sim glint_controller nlohmann_json::nlohmann_json)
