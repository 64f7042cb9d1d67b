# geometry/: header-only rotations, angles and the optics of a flat reflecting surface, shared by
# every algorithm room (Eigen only).
add_library(glint_geometry INTERFACE)
glint_room(glint_geometry geometry)
target_link_libraries(glint_geometry INTERFACE Eigen3::Eigen)
