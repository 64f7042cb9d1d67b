# view/: glint-view, the swarm in the browser (docs/view.md).
#  - glint_view: the model (swarm_view) and its JSON; plain C++, no LCM, no HTTP.
#  - glint_view_inputs: glint messages -> the model's inputs, bounded (sanity/), and the replayer.
#  - glint_view_http: the HTTP server (cpp-httplib, Debian's libcpp-httplib-dev).
#  - glint-view: the process (runtime/process.hpp) tying them together.
find_package(nlohmann_json 3 REQUIRED)
find_package(PkgConfig REQUIRED)
# Debian builds cpp-httplib as a library with OpenSSL, zlib and brotli; its Cflags carry the
# matching CPPHTTPLIB_*_SUPPORT defines, which the header's declarations depend on.
pkg_check_modules(CPPHTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)

add_library(glint_view STATIC swarm_view.cpp snapshot_json.cpp)
glint_room(glint_view view)
target_link_libraries(glint_view PUBLIC glint_sanity PRIVATE nlohmann_json::nlohmann_json)

add_library(glint_view_inputs STATIC view_inputs.cpp replay.cpp)
target_link_libraries(glint_view_inputs PUBLIC glint_view glint_geometry glint_sanity_messages glint_runtime
                      PRIVATE nlohmann_json::nlohmann_json)

add_library(glint_view_http STATIC http_server.cpp bounded_server.cpp)
target_link_libraries(glint_view_http PUBLIC glint_view PRIVATE PkgConfig::CPPHTTPLIB Threads::Threads)

add_executable(glint-view view_main.cpp)
glint_room(glint-view view)
target_link_libraries(glint-view PRIVATE glint_view_inputs glint_view_http glint_runtime)
# The build tree's page (the installed tree's is PREFIX/share/glint/view: runtime/data_dir.hpp).
target_compile_definitions(glint-view PRIVATE GLINT_VIEW_PAGE_DIR="${CMAKE_CURRENT_SOURCE_DIR}/page")
