# Ground side: the fitter (Eigen) and the `starcal` command line, one static
# library per concern, each in its own folder. A library uses only the ones
# below it (docs/design.md draws the picture):
#
#   app -> recal -> sky -> fit -> table -> models -> core -> io
#          sky -> sim -> core, io
#
# tests/layering/check_ground_layers.cmake checks the includes and the link graph.
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
# ERFA (Debian liberfa-dev): apparent star places for the orbit simulator.
find_path(STARCAL_ERFA_INCLUDE_DIR erfa.h REQUIRED)
find_library(STARCAL_ERFA_LIBRARY erfa REQUIRED)
add_library(starcal_erfa INTERFACE)
target_include_directories(starcal_erfa SYSTEM INTERFACE ${STARCAL_ERFA_INCLUDE_DIR})
target_link_libraries(starcal_erfa INTERFACE ${STARCAL_ERFA_LIBRARY} m)
# libcrypto's EVP digest: the SHA-256 of every input file the reports record.
find_package(OpenSSL REQUIRED COMPONENTS Crypto)

# starcal_ground_library(<concern> SOURCES <files> DEPS <targets>): the static
# library starcal_ground_<concern> from ground/<concern>/, whose public headers
# are ground/<concern>/include/starcal/ground/<concern>/*.hpp.
function(starcal_ground_library concern)
  cmake_parse_arguments(L "" "" "SOURCES;DEPS" ${ARGN})
  set(target starcal_ground_${concern})
  add_library(${target} STATIC ${L_SOURCES})
  add_library(starcal::ground_${concern} ALIAS ${target})
  target_include_directories(${target} PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
  target_link_libraries(${target} PUBLIC ${L_DEPS})
  target_compile_features(${target} PUBLIC cxx_std_20)
  # The flight side's warnings (-Werror only when starcal is the top-level
  # project). Eigen, CLI11 and nlohmann-json come in as imported targets,
  # whose headers are SYSTEM includes: their warnings are not ours.
  target_compile_options(${target} PRIVATE ${STARCAL_LIBRARY_WARNINGS})
endfunction()

# Lowest first: each folder may use only the folders added before it.
add_subdirectory(io)
add_subdirectory(core)
add_subdirectory(models)
add_subdirectory(sim)
add_subdirectory(table)
add_subdirectory(fit)
add_subdirectory(sky)
add_subdirectory(recal)

# Every ground library, for the tests and the benchmarks.
add_library(starcal_ground INTERFACE)
add_library(starcal::ground ALIAS starcal_ground)
target_link_libraries(starcal_ground INTERFACE
  starcal_ground_io starcal_ground_core starcal_ground_models starcal_ground_sim
  starcal_ground_table starcal_ground_fit starcal_ground_sky starcal_ground_recal)

add_subdirectory(app)
