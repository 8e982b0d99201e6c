# Example firmware project that uses an installed starcal
# (`cmake --install <build> --prefix <prefix>`, then CMAKE_PREFIX_PATH=<prefix>).
cmake_minimum_required(VERSION 3.25)
project(starcal_consumer_package LANGUAGES CXX)

find_package(starcal 0.1 REQUIRED)

add_executable(consumer ../consumer_main.cpp)
target_link_libraries(consumer PRIVATE starcal::flight)
target_compile_options(consumer PRIVATE -fno-exceptions -fno-rtti -Wall -Wextra -Werror)
