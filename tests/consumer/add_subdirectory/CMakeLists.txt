# Example firmware project that vendors starcal as a source tree
# (e.g. a git submodule) and takes only the flight runtime from it. No
# option is set: vendored, starcal configures only the runtime by itself
# (its ground fitter, tests and their dependencies are off).
cmake_minimum_required(VERSION 3.25)
project(starcal_consumer_subdir LANGUAGES CXX)

set(STARCAL_SOURCE_DIR "${CMAKE_CURRENT_LIST_DIR}/../../.." CACHE PATH "starcal source tree")
add_subdirectory(${STARCAL_SOURCE_DIR} starcal EXCLUDE_FROM_ALL)

add_executable(consumer ../consumer_main.cpp)
target_link_libraries(consumer PRIVATE starcal::flight)
target_compile_options(consumer PRIVATE -fno-exceptions -fno-rtti -Wall -Wextra -Werror)
