# Ground side: the fitter library (Eigen) and the `starcal` command line.
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)

file(GLOB STARCAL_GROUND_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(starcal_ground STATIC ${STARCAL_GROUND_SOURCES})
add_library(starcal::ground ALIAS starcal_ground)
target_include_directories(starcal_ground PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(starcal_ground PUBLIC starcal::flight Eigen3::Eigen nlohmann_json::nlohmann_json)
target_compile_features(starcal_ground PUBLIC cxx_std_20)
target_compile_options(starcal_ground PRIVATE -Wall -Wextra)
# The version a report records and `starcal --version` prints, given to the
# one file that defines it (the others need not recompile when it changes).
set(STARCAL_VERSION_SOURCES ${STARCAL_GROUND_SOURCES})
list(FILTER STARCAL_VERSION_SOURCES INCLUDE REGEX "/report_trace\\.cpp$")
set_source_files_properties(${STARCAL_VERSION_SOURCES} PROPERTIES COMPILE_DEFINITIONS "STARCAL_VERSION=\"${PROJECT_VERSION}\"")

# Each ground/app/cmd_*.cpp registers one subcommand (see command.hpp).
file(GLOB STARCAL_APP_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/app/*.cpp)
add_executable(starcal ${STARCAL_APP_SOURCES})
target_link_libraries(starcal PRIVATE starcal::ground CLI11::CLI11)
target_compile_options(starcal PRIVATE -Wall -Wextra)
install(TARGETS starcal RUNTIME DESTINATION bin)
