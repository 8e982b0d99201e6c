# The table format, conventions and status codes shared by flight and ground.
# Header-only, C++17, flight rules apply (no heap, no exceptions).
add_library(starcal_common INTERFACE)
add_library(starcal::common ALIAS starcal_common)
target_include_directories(starcal_common INTERFACE
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:include>)
target_compile_features(starcal_common INTERFACE cxx_std_17)

# ---- install / export: exported as starcal::common ----
include(GNUInstallDirs)
set_target_properties(starcal_common PROPERTIES EXPORT_NAME common)
install(TARGETS starcal_common EXPORT starcalTargets COMPONENT flight)
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} COMPONENT flight
        FILES_MATCHING PATTERN "*.hpp" PATTERN "*.h")
