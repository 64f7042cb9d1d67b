# glint_controller: the formation controller's algorithm library (no LCM).
# Included by controller/CMakeLists.txt; sources by name so the process's main stays out.
add_library(glint_controller STATIC ${CMAKE_CURRENT_LIST_DIR}/formation_controller.cpp)
target_include_directories(glint_controller PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(glint_controller PUBLIC Eigen3::Eigen)
