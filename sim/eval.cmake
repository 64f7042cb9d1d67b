# glint_eval: the metrics of a recorded run (Eq. 33, Eq. 34, convergence; no LCM), and
# glint-eval, which reads an LCM log and writes summary.json, CSV series and plots.
# Included by sim/CMakeLists.txt.
find_package(nlohmann_json 3 REQUIRED)

add_library(glint_eval STATIC ${CMAKE_CURRENT_LIST_DIR}/eval.cpp)
target_include_directories(glint_eval PUBLIC ${PROJECT_SOURCE_DIR})
# fitFormationYaw (controller/formation_controller.hpp) for Eq. 34.
target_link_libraries(glint_eval PUBLIC glint_controller Eigen3::Eigen)

add_executable(glint-eval ${CMAKE_CURRENT_LIST_DIR}/tools/eval_main.cpp)
target_link_libraries(glint-eval PRIVATE glint_eval glint_lcmtypes nlohmann_json::nlohmann_json CLI11::CLI11)
# Where scripts/plot_run.py lives; $GLINT_SCRIPTS_DIR overrides it at run time.
target_compile_definitions(glint-eval PRIVATE GLINT_SCRIPTS_DIR="${PROJECT_SOURCE_DIR}/scripts")
