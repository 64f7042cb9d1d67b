# glint: relative-localization middleware for UAV teams (BSD-3-Clause, see LICENSE).
cmake_minimum_required(VERSION 3.16)
project(glint VERSION 0.1.0 LANGUAGES CXX)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
add_compile_options(-Wall -Wextra)
# All executables land in build/bin so scripts and tests find them in one place.
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

option(GLINT_BUILD_TESTS "Build the GoogleTest suite" ON)
option(GLINT_BUILD_BENCHMARKS "Build the Google Benchmark programs" ON)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs videoio)
find_package(spdlog REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(CLI11 REQUIRED)
find_package(Threads REQUIRED)
find_package(OpenSSL REQUIRED COMPONENTS Crypto)  # HMAC-SHA256 for signed messages (runtime/signing)
find_package(Java 11 COMPONENTS Development)
include(cmake/FindLCMRobust.cmake)

include(cmake/GlintRooms.cmake)

# The rooms, lowest layer first (ARCHITECTURE.md draws the arrows between them). A room's
# libraries link only the rooms below it; the swarm-wide tools (swarm/) may use everything.
add_subdirectory(lcmtypes)
add_subdirectory(runtime)
add_subdirectory(sanity)
add_subdirectory(geometry)
add_subdirectory(vision)
add_subdirectory(estimator)
add_subdirectory(controller)
add_subdirectory(autopilot)
add_subdirectory(uwb)
add_subdirectory(recorder)
add_subdirectory(export)
add_subdirectory(sim)
add_subdirectory(agents)
add_subdirectory(importers)
add_subdirectory(swarm)
add_subdirectory(view)

# cmake --install, the exported CMake package (find_package(glint)) and the .deb (CPack).
include(cmake/GlintInstall.cmake)

if(GLINT_BUILD_TESTS)
  find_package(GTest REQUIRED)
  enable_testing()
  include(GoogleTest)
  add_subdirectory(test)
endif()
