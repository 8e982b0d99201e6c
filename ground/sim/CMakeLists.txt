# The simulated star tracker on a turntable: campaigns, validation sets and
# their truth, for `starcal simulate`, `demo`, the sky test and the tests;
# and on orbit (preset "orbit"), observing the bright-star list with ERFA's
# apparent places.

# The bright-star list, compiled into the binary: starcal needs no source
# tree at run time (data/README.md says where the list comes from).
set(star_list_csv ${CMAKE_CURRENT_SOURCE_DIR}/data/bright_stars.csv)
set(star_list_cpp ${CMAKE_CURRENT_BINARY_DIR}/bright_stars_embedded.cpp)
add_custom_command(
  OUTPUT ${star_list_cpp}
  COMMAND ${CMAKE_COMMAND} -DINPUT=${star_list_csv} -DOUTPUT=${star_list_cpp}
          -DFUNCTION=starcal::ground::bright_star_list_csv -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_text.cmake
  DEPENDS ${star_list_csv} ${CMAKE_CURRENT_SOURCE_DIR}/embed_text.cmake
  COMMENT "Compiling the bright-star list into the simulator"
  VERBATIM)

starcal_ground_library(sim
  SOURCES
    simulator.cpp
    star_list.cpp
    apparent_place.cpp
    orbit_simulator.cpp
    ${star_list_cpp}
  DEPS starcal_ground_core starcal_ground_io Eigen3::Eigen nlohmann_json::nlohmann_json starcal_erfa)
