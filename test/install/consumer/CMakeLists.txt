# A project outside glint that uses its exported package: the message types and the runtime.
cmake_minimum_required(VERSION 3.16)
project(glint_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
find_package(glint 0.1 REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE glint::runtime glint::lcmtypes)
