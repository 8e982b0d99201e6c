# A C firmware project that vendors starcal (git submodule at ./starcal) and
# embeds a table exported with
#   starcal export-c table.bin --out calibration_table.h --source calibration_table.c \
#     --symbol calibration_table --section .calibration --align 32
# Configured with starcal's toolchains/cortex-m7.cmake by the ctest
# consumer.firmware; README's "Using the runtime in firmware" shows this file.
cmake_minimum_required(VERSION 3.25)
project(tracker_firmware LANGUAGES C CXX)

add_subdirectory(starcal)   # only the flight runtime: nothing looks for Eigen, CLI11, nlohmann-json, GoogleTest

add_executable(firmware main.c calibration_table.c)
target_link_libraries(firmware PRIVATE starcal::flight_c)   # C; C++ code links starcal::flight
