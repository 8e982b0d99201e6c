# Header-only flight runtime: no Eigen, no ground code, no heap.
add_library(starcal_flight INTERFACE)
add_library(starcal::flight ALIAS starcal_flight)
target_include_directories(starcal_flight INTERFACE
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:include>)
target_link_libraries(starcal_flight INTERFACE starcal_common)
target_compile_features(starcal_flight INTERFACE cxx_std_17)

# Bit-identical float answers on every target need IEEE arithmetic without
# fused multiply-add contraction: GCC contracts a*b+c by default (-std=gnu++17,
# and in C++ even with -std=c++17) wherever the ISA has FMA (Cortex-M7,
# AArch64, PowerPC, x86-64-v3), Clang within an expression. The runtime is
# header-only, so its arithmetic is compiled by the consumer: hence a usage
# requirement (docs/design.md, "Floating-point contraction", has the measured
# difference without it). OFF: the compiler may fuse; answers then differ from
# the ground's and the golden vectors in the last bits of float.
option(STARCAL_FLIGHT_FP_CONTRACT_OFF "Consumers of starcal::flight compile with -ffp-contract=off" ON)
if(STARCAL_FLIGHT_FP_CONTRACT_OFF)
  target_compile_options(starcal_flight INTERFACE
    "$<$<OR:$<COMPILE_LANG_AND_ID:CXX,GNU,Clang,AppleClang>,$<COMPILE_LANG_AND_ID:C,GNU,Clang,AppleClang>>:-ffp-contract=off>")
endif()

# The C interface (starcal/flight/starcal.h): one C++ source compiled into a
# static library that C code links. STARCAL_C_CAPACITY (mesh nodes per axis)
# fixes the store size for both sides, so it is a usage requirement too.
set(STARCAL_C_CAPACITY 16 CACHE STRING "Mesh capacity (nodes per axis) of the C interface: 10, 16 or 32")
set_property(CACHE STARCAL_C_CAPACITY PROPERTY STRINGS 10 16 32)
add_library(starcal_flight_c STATIC src/starcal_c.cpp)
add_library(starcal::flight_c ALIAS starcal_flight_c)
target_link_libraries(starcal_flight_c PRIVATE starcal_flight)
target_include_directories(starcal_flight_c PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:include>)
target_compile_definitions(starcal_flight_c PUBLIC STARCAL_C_CAPACITY=${STARCAL_C_CAPACITY})
target_compile_options(starcal_flight_c PRIVATE -fno-exceptions -fno-rtti ${STARCAL_LIBRARY_WARNINGS})
set_target_properties(starcal_flight_c PROPERTIES EXPORT_NAME flight_c)

# ---- install / export ----
# `cmake --install` puts the flight and common headers under include/ and
# starcalConfig.cmake, starcalConfigVersion.cmake and starcalTargets.cmake
# under lib/cmake/starcal, so that a firmware project can say
#   find_package(starcal 0.1 REQUIRED)
#   target_link_libraries(fw PRIVATE starcal::flight)
# The export set holds the runtime and the C interface: no Eigen, no ground code.
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
set_target_properties(starcal_flight PROPERTIES EXPORT_NAME flight)
install(TARGETS starcal_flight starcal_flight_c EXPORT starcalTargets COMPONENT flight)
# For a firmware build that compiles the C interface itself instead of linking starcal::flight_c.
install(FILES src/starcal_c.cpp DESTINATION ${CMAKE_INSTALL_DATADIR}/starcal/src COMPONENT flight)
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} COMPONENT flight
        FILES_MATCHING PATTERN "*.hpp" PATTERN "*.h")
set(STARCAL_CMAKE_INSTALL_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/starcal)
install(EXPORT starcalTargets NAMESPACE starcal:: DESTINATION ${STARCAL_CMAKE_INSTALL_DIR}
        COMPONENT flight)
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/starcalConfig.cmake.in
  ${PROJECT_BINARY_DIR}/starcalConfig.cmake INSTALL_DESTINATION ${STARCAL_CMAKE_INSTALL_DIR})
write_basic_package_version_file(${PROJECT_BINARY_DIR}/starcalConfigVersion.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion ARCH_INDEPENDENT)
install(FILES ${PROJECT_BINARY_DIR}/starcalConfig.cmake ${PROJECT_BINARY_DIR}/starcalConfigVersion.cmake
        DESTINATION ${STARCAL_CMAKE_INSTALL_DIR} COMPONENT flight)
