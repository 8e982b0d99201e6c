# Header-only flight runtime: no Eigen, no ground code, no heap.
add_library(starcal_flight INTERFACE)
add_library(starcal::flight ALIAS starcal_flight)
target_include_directories(starcal_flight INTERFACE
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:include>)
target_link_libraries(starcal_flight INTERFACE starcal_common)
target_compile_features(starcal_flight INTERFACE cxx_std_17)
