# The table format, conventions and status codes shared by flight and ground.
# Header-only, C++17, flight rules apply (no heap, no exceptions).
add_library(starcal_common INTERFACE)
add_library(starcal::common ALIAS starcal_common)
target_include_directories(starcal_common INTERFACE
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:include>)
target_compile_features(starcal_common INTERFACE cxx_std_17)
