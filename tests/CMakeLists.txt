# GoogleTest: the package's CMake config (GTest::gtest, GTest::gtest_main)
# when it is there, else built from its source tree (Debian's libgtest-dev
# ships both). Cross builds always build the source tree: the host's libgtest
# is for the host.
set(STARCAL_GTEST_SOURCE_DIR /usr/src/googletest CACHE PATH
    "GoogleTest source tree, built when no GTest CMake package is used")
if(NOT CMAKE_CROSSCOMPILING)
  find_package(GTest CONFIG QUIET)
endif()
if(NOT GTest_FOUND)
  if(NOT EXISTS ${STARCAL_GTEST_SOURCE_DIR}/CMakeLists.txt)
    message(FATAL_ERROR "GoogleTest: no GTest CMake package found and no source tree at "
                        "STARCAL_GTEST_SOURCE_DIR=${STARCAL_GTEST_SOURCE_DIR}")
  endif()
  set(BUILD_GMOCK OFF CACHE BOOL "" FORCE)
  set(INSTALL_GTEST OFF CACHE BOOL "" FORCE)
  add_subdirectory(${STARCAL_GTEST_SOURCE_DIR} ${CMAKE_BINARY_DIR}/googletest EXCLUDE_FROM_ALL)
endif()
include(GoogleTest)

# QEMU 7.2 qemu-ppc traps glibc's ISA 3.0 mffs forms (sin, cos, atan2, ...
# in the fixtures): a test executable run there links the handler that
# emulates them; see the file's header. Nothing elsewhere.
function(starcal_qemu_ppc_fixup target)
  if(CMAKE_CROSSCOMPILING AND CMAKE_SYSTEM_PROCESSOR STREQUAL "powerpc")
    target_sources(${target} PRIVATE ${PROJECT_SOURCE_DIR}/tests/firmware/qemu_ppc_mffs_fixup.cpp)
  endif()
endfunction()

# Shared test helpers live in tests/support/ and are included as
# "support/<name>.hpp" (tests/ is every test target's include root).

# Flight tests: the runtime alone, no Eigen, runnable under qemu-user.
set(STARCAL_FLIGHT_TEST_SOURCES
  flight/test_allocation.cpp
  flight/test_corrector.cpp
  flight/test_crc32.cpp
  flight/test_faults.cpp
  flight/test_exact_lookup.cpp
  flight/test_faults_threads.cpp
  flight/test_golden_bits.cpp
  flight/test_lookup_grid.cpp
  flight/test_stored_geometry.cpp
  flight/test_precision.cpp
  flight/test_runtime_agreement.cpp
  flight/test_scurve.cpp
  flight/test_star_sigma.cpp
  flight/test_stored_number.cpp
  flight/test_table_decoder.cpp
  flight/test_table_members.cpp
  flight/test_scrub_sum.cpp
  flight/test_table_plausibility.cpp
  flight/test_table_store.cpp
  flight/test_thermal.cpp)
add_executable(starcal_flight_tests ${STARCAL_FLIGHT_TEST_SOURCES})
target_include_directories(starcal_flight_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(starcal_flight_tests PRIVATE starcal::flight GTest::gtest_main)
target_compile_options(starcal_flight_tests PRIVATE ${STARCAL_FLIGHT_WARNINGS})
# The RAM-upset tests reach into a store's active table
# (TableStoreFaultInjection, table_store.hpp): only test targets define this.
target_compile_definitions(starcal_flight_tests PRIVATE STARCAL_FAULT_INJECTION)
# Bit-identical float results across x86-64, PowerPC and AArch64
# (test_golden_bits.cpp): no fused multiply-add contraction, which GCC does
# by default in C++ where the ISA has FMA. Target-wide: the runtime is
# header-only, and inline functions instantiated in several test files must
# be compiled the same way (the linker keeps one copy).
target_compile_options(starcal_flight_tests PRIVATE -ffp-contract=off)
starcal_qemu_ppc_fixup(starcal_flight_tests)
gtest_discover_tests(starcal_flight_tests DISCOVERY_TIMEOUT 120)

# The frame batch: its own executable, built with what lets the
# compiler vectorise pass 1 (-O3, no errno from sqrt, and the host's vector
# gathers when not cross-compiling), so that the vector code is what the
# bit-for-bit comparison with correct_star() checks. -ffp-contract=off as
# above: the frame and correct_star() must round alike.
add_executable(starcal_frame_tests ${CMAKE_CURRENT_SOURCE_DIR}/frame/test_frame_corrector.cpp)
target_include_directories(starcal_frame_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(starcal_frame_tests PRIVATE starcal::flight GTest::gtest_main)
target_compile_options(starcal_frame_tests PRIVATE ${STARCAL_FLIGHT_WARNINGS} -ffp-contract=off
                       -O3 -fno-math-errno -fno-trapping-math)
# valgrind 3.19 cannot run AVX-512 code: its preset asks for x86-64-v3 (AVX2
# gathers, which it runs). Empty: the toolchain's default.
set(STARCAL_FRAME_TEST_MARCH "native" CACHE STRING "-march for starcal_frame_tests on x86-64 hosts")
if(NOT CMAKE_CROSSCOMPILING AND CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64" AND STARCAL_FRAME_TEST_MARCH)
  include(CheckCXXCompilerFlag)
  string(MAKE_C_IDENTIFIER "STARCAL_HAVE_MARCH_${STARCAL_FRAME_TEST_MARCH}" have_march)
  check_cxx_compiler_flag(-march=${STARCAL_FRAME_TEST_MARCH} ${have_march})
  if(${have_march})
    target_compile_options(starcal_frame_tests PRIVATE -march=${STARCAL_FRAME_TEST_MARCH})
  endif()
endif()
starcal_qemu_ppc_fixup(starcal_frame_tests)
gtest_discover_tests(starcal_frame_tests DISCOVERY_TIMEOUT 120)

# The C interface (starcal::flight_c) driven from C++: ctest names c_api.CApi.*
# (the pure-C programs and the object checks are in tests/firmware/c_api.cmake).
add_executable(starcal_c_api_tests ${CMAKE_CURRENT_SOURCE_DIR}/c_api/test_c_api.cpp)
target_link_libraries(starcal_c_api_tests PRIVATE starcal::flight_c starcal::flight GTest::gtest_main)
target_include_directories(starcal_c_api_tests PRIVATE ${PROJECT_SOURCE_DIR}/tests/firmware ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_options(starcal_c_api_tests PRIVATE ${STARCAL_FLIGHT_WARNINGS})
target_compile_definitions(starcal_c_api_tests PRIVATE STARCAL_FAULT_INJECTION)
starcal_qemu_ppc_fixup(starcal_c_api_tests)
gtest_discover_tests(starcal_c_api_tests TEST_PREFIX "c_api." DISCOVERY_TIMEOUT 120)

# Ground tests: fitter, simulator, CLI contracts.
if(STARCAL_BUILD_GROUND)
  set(STARCAL_GROUND_TEST_SOURCES
    ground/app/test_bad_input_apply.cpp
    ground/app/test_bad_input_fit.cpp
    ground/io/test_bad_input_outputs.cpp
    ground/io/test_bad_input_reading.cpp
    ground/core/test_campaign.cpp
    ground/io/test_csv.cpp
    ground/fit/test_evaluation.cpp
    ground/app/test_export_c.cpp
    ground/app/test_fit_cli.cpp
    ground/fit/test_fit_plots.cpp
    ground/fit/test_fit_command.cpp
    ground/core/test_interior_orientation.cpp
    ground/models/test_neural_net.cpp
    ground/sim/test_orbit_simulation.cpp
    ground/fit/test_paper_figures.cpp
    ground/models/test_radial_model.cpp
    ground/fit/test_report_geometry.cpp
    ground/recal/test_recalibrate.cpp
    ground/core/test_residual_field.cpp
    ground/fit/test_scurve.cpp
    ground/sky/test_sky.cpp
    ground/sky/test_sky_pipeline.cpp
    ground/fit/test_star_sigma.cpp
    ground/io/test_svg_plot.cpp
    ground/table/test_table_writer.cpp
    ground/fit/test_thermal_fit.cpp
    ground/sim/test_thermal_simulation.cpp
    ground/app/test_user_outputs.cpp
    ground/models/test_zone_model.cpp)
  add_executable(starcal_ground_tests ${STARCAL_GROUND_TEST_SOURCES})
  target_include_directories(starcal_ground_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(starcal_ground_tests PRIVATE starcal::ground GTest::gtest_main)
  target_compile_definitions(starcal_ground_tests PRIVATE STARCAL_CLI="$<TARGET_FILE:starcal>"
                             STARCAL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  add_dependencies(starcal_ground_tests starcal)
  gtest_discover_tests(starcal_ground_tests DISCOVERY_TIMEOUT 120)
endif()

# The libFuzzer targets: tests/fuzz/ and docs/reliability.md.
if(STARCAL_BUILD_FUZZ)
  add_subdirectory(fuzz)
endif()

# Every common/ and flight/ header compiles alone and together with g++ and
# clang++ under the flight flags; see tests/header_check/.
if(NOT CMAKE_CROSSCOMPILING)
  add_subdirectory(header_check)
endif()

# ground/'s one-way dependency order: includes and library links.
if(STARCAL_BUILD_GROUND)
  set(links_file ${CMAKE_CURRENT_BINARY_DIR}/ground_links.cmake)
  set(links_text "")
  foreach(layer io core models sim table fit sky recal app)
    if(layer STREQUAL "app")
      set(target starcal)
    else()
      set(target starcal_ground_${layer})
    endif()
    get_target_property(libs ${target} LINK_LIBRARIES)
    if(NOT libs)
      set(libs "")
    endif()
    string(APPEND links_text "set(starcal_links_${layer} \"${libs}\")\n")
  endforeach()
  file(WRITE ${links_file} "${links_text}")
  add_test(NAME ground.layering
    COMMAND ${CMAKE_COMMAND} -DGROUND_DIR=${PROJECT_SOURCE_DIR}/ground -DLINKS_FILE=${links_file}
            -P ${CMAKE_CURRENT_SOURCE_DIR}/layering/check_ground_layers.cmake)
endif()

# The README's two commands and their package lists (.ci/).
if(NOT CMAKE_CROSSCOMPILING)
  add_test(NAME ci.package_lists COMMAND ${CMAKE_COMMAND} -DROOT=${PROJECT_SOURCE_DIR} -P ${CMAKE_CURRENT_SOURCE_DIR}/ci/check_ci.cmake)
endif()

# The OpenCV camera export checked against OpenCV itself, where OpenCV is
# installed (the fitter never links it).
if(STARCAL_BUILD_GROUND AND NOT CMAKE_CROSSCOMPILING)
  find_package(OpenCV QUIET COMPONENTS core calib3d)
  if(OpenCV_FOUND)
    add_executable(starcal_opencv_tests ${CMAKE_CURRENT_SOURCE_DIR}/opencv/test_opencv_camera.cpp)
    target_link_libraries(starcal_opencv_tests PRIVATE starcal::ground GTest::gtest_main ${OpenCV_LIBS})
    target_include_directories(starcal_opencv_tests SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
    gtest_discover_tests(starcal_opencv_tests DISCOVERY_TIMEOUT 120)
  else()
    message(STATUS "OpenCV not found: the OpenCV camera-file test is skipped")
  endif()
endif()

# The library version macros (starcal_version.h) are the project version;
# the negative control runs the same check against another version.
add_test(NAME version.matches_project
  COMMAND ${CMAKE_COMMAND} -DHEADER=${PROJECT_SOURCE_DIR}/flight/include/starcal/flight/starcal_version.h
          -DVERSION=${PROJECT_VERSION} -P ${PROJECT_SOURCE_DIR}/cmake/check-version.cmake)
add_test(NAME version.matches_project_negative_control
  COMMAND ${CMAKE_COMMAND} -DHEADER=${PROJECT_SOURCE_DIR}/flight/include/starcal/flight/starcal_version.h
          -DVERSION=${PROJECT_VERSION_MAJOR}.${PROJECT_VERSION_MINOR}.99 -P ${PROJECT_SOURCE_DIR}/cmake/check-version.cmake)
set_tests_properties(version.matches_project_negative_control PROPERTIES WILL_FAIL TRUE)
