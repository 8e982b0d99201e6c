cmake_minimum_required(VERSION 3.25)
project(starcal VERSION 0.1.0 LANGUAGES CXX)

# Which parts to build. Built on its own, starcal builds the ground fitter and
# the tests. Vendored into a firmware project (add_subdirectory), it is a
# library: only the flight runtime (starcal::flight, starcal::flight_c) and
# common/ are configured, nothing looks for Eigen, CLI11, nlohmann-json, OpenSSL or
# GoogleTest, and the options below turn the rest back on if wanted.
set(STARCAL_IS_TOP_LEVEL ${PROJECT_IS_TOP_LEVEL})
option(STARCAL_BUILD_GROUND "Build the ground fitter and the starcal CLI (needs Eigen, CLI11, nlohmann-json, OpenSSL)"
       ${STARCAL_IS_TOP_LEVEL})
option(STARCAL_BUILD_TESTS "Build the test suite (needs GoogleTest)" ${STARCAL_IS_TOP_LEVEL})
option(STARCAL_BUILD_BENCH "Build the benchmarks (needs Google Benchmark, OpenCV)" OFF)
option(STARCAL_BUILD_FUZZ "Build the libFuzzer targets (clang only)" OFF)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "" FORCE)
endif()

# Strict warnings for every flight-facing translation unit.
set(STARCAL_FLIGHT_WARNINGS -Wall -Wextra -Wconversion -Wshadow -Werror)
# What starcal compiles in a vendoring project (the C interface): the same
# warnings, but a newer compiler's new warning must not break someone else's build.
if(STARCAL_IS_TOP_LEVEL)
  set(STARCAL_LIBRARY_WARNINGS ${STARCAL_FLIGHT_WARNINGS})
else()
  set(STARCAL_LIBRARY_WARNINGS -Wall -Wextra -Wconversion -Wshadow)
endif()

add_subdirectory(common)
add_subdirectory(flight)
if(STARCAL_BUILD_GROUND)
  add_subdirectory(ground)
endif()
if(STARCAL_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(STARCAL_BUILD_BENCH)
  enable_testing()  # the bench runs are ctest tests (label "bench")
  add_subdirectory(bench)
endif()

# Firmware targets: bare-metal test images, golden-data check, size probes
# (tests/firmware) and the consumer examples (tests/consumer). Bare-metal presets turn
# STARCAL_BUILD_TESTS off (no GoogleTest there) and this on.
option(STARCAL_BUILD_FIRMWARE_TESTS "Build tests/firmware and tests/consumer" ${STARCAL_BUILD_TESTS})
if(STARCAL_BUILD_FIRMWARE_TESTS)
  enable_language(C)  # the C interface's tests are C programs
  enable_testing()
  add_subdirectory(tests/firmware)
  if(NOT CMAKE_CROSSCOMPILING)
    add_subdirectory(tests/consumer)
  endif()
endif()
