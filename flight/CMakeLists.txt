# Header-only flight runtime: no Eigen, no ground code, no heap.
add_library(starcal_flight INTERFACE)
add_library(starcal::flight ALIAS starcal_flight)
target_include_directories(starcal_flight INTERFACE
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:include>)
target_link_libraries(starcal_flight INTERFACE starcal_common)
target_compile_features(starcal_flight INTERFACE cxx_std_17)

# ---- install / export ----
# `cmake --install` puts the flight and common headers under include/ and
# starcalConfig.cmake, starcalConfigVersion.cmake and starcalTargets.cmake
# under lib/cmake/starcal, so that a firmware project can say
#   find_package(starcal 0.1 REQUIRED)
#   target_link_libraries(fw PRIVATE starcal::flight)
# The export set holds only INTERFACE targets: no Eigen, no ground code.
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
set_target_properties(starcal_flight PROPERTIES EXPORT_NAME flight)
install(TARGETS starcal_flight EXPORT starcalTargets COMPONENT flight)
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
