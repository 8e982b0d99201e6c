# GoogleTest: the host's package when it is there, else built from
# /usr/src/googletest (cross builds cannot use the host's libgtest).
find_package(GTest QUIET)
if(NOT GTest_FOUND OR CMAKE_CROSSCOMPILING)
  set(BUILD_GMOCK OFF CACHE BOOL "" FORCE)
  set(INSTALL_GTEST OFF CACHE BOOL "" FORCE)
  add_subdirectory(/usr/src/googletest ${CMAKE_BINARY_DIR}/googletest EXCLUDE_FROM_ALL)
endif()
include(GoogleTest)

# Flight tests: the runtime alone, no Eigen, runnable under qemu-user.
file(GLOB STARCAL_FLIGHT_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/flight/*.cpp)
if(STARCAL_FLIGHT_TEST_SOURCES)
  add_executable(starcal_flight_tests ${STARCAL_FLIGHT_TEST_SOURCES})
  target_link_libraries(starcal_flight_tests PRIVATE starcal::flight GTest::gtest_main)
  target_compile_options(starcal_flight_tests PRIVATE ${STARCAL_FLIGHT_WARNINGS})
  gtest_discover_tests(starcal_flight_tests DISCOVERY_TIMEOUT 120)
endif()

# Ground tests: fitter, simulator, CLI contracts.
if(STARCAL_BUILD_GROUND)
  file(GLOB STARCAL_GROUND_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/ground/*.cpp)
  if(STARCAL_GROUND_TEST_SOURCES)
    add_executable(starcal_ground_tests ${STARCAL_GROUND_TEST_SOURCES})
    target_link_libraries(starcal_ground_tests PRIVATE starcal::ground GTest::gtest_main)
    target_compile_definitions(starcal_ground_tests PRIVATE
      STARCAL_CLI="$<TARGET_FILE:starcal>"
      STARCAL_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data")
    add_dependencies(starcal_ground_tests starcal)
    gtest_discover_tests(starcal_ground_tests DISCOVERY_TIMEOUT 120)
  endif()
endif()
