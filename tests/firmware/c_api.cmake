# The C interface (flight/include/starcal/flight/starcal.h, starcal::flight_c),
# included from tests/firmware/CMakeLists.txt. Tests c_api.*:
#   every build:  c_api.no_constructors (objdump: no .init_array in the library,
#                 with a negative control), c_api.symbols (nm: no heap, no
#                 exception support in the library)
#   bare metal:   c_api.firmware_golden (pure-C application, golden vectors
#                 under QEMU), c_api.table_section (a table from export-c
#                 --source --section --align, placed and checked in the image)
#   host:         c_api.pure_c_golden (the same C program, gcc -std=c99 -pedantic)
# The GoogleTest suite c_api.CApi.* is in tests/c_api/.
if(NOT CMAKE_OBJDUMP)
  find_program(CMAKE_OBJDUMP objdump)
endif()

# A sanitizer build adds its own module constructors to every object by
# design, so the check means something only in ordinary builds.
if(NOT CMAKE_CXX_FLAGS MATCHES "-fsanitize")
  add_test(NAME c_api.no_constructors
    COMMAND ${CMAKE_COMMAND} -DOBJDUMP=${CMAKE_OBJDUMP} -DOBJECT=$<TARGET_FILE:starcal_flight_c>
            -P ${STARCAL_FW_DIR}/check-no-constructors.cmake)
endif()
add_library(starcal_static_ctor_negative OBJECT static_ctor_negative.cpp)
add_test(NAME c_api.no_constructors_negative_control
  COMMAND ${CMAKE_COMMAND} -DOBJDUMP=${CMAKE_OBJDUMP} -DOBJECT=$<TARGET_OBJECTS:starcal_static_ctor_negative>
          -P ${STARCAL_FW_DIR}/check-no-constructors.cmake)
set_tests_properties(c_api.no_constructors_negative_control PROPERTIES WILL_FAIL TRUE)
add_test(NAME c_api.symbols
  COMMAND ${CMAKE_COMMAND} -DNM=${CMAKE_NM} -DIMAGE=$<TARGET_FILE:starcal_flight_c> -P ${STARCAL_FW_DIR}/check-symbols.cmake)
# the library is not built by default in a vendored build; here the tests need it
add_custom_target(starcal_flight_c_for_tests ALL DEPENDS starcal_flight_c starcal_static_ctor_negative)

# A C99 application on the C interface: strict C, linked by the C compiler
# (the interface's object needs nothing of the C++ runtime).
function(starcal_c_api_program name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE starcal::flight_c)
  target_include_directories(${name} PRIVATE ${STARCAL_FW_DIR})
  set_target_properties(${name} PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF LINKER_LANGUAGE C)
  target_compile_options(${name} PRIVATE -Wall -Wextra -Werror -pedantic)
  if(CMAKE_SYSTEM_NAME STREQUAL "Linux")
    target_link_libraries(${name} PRIVATE m)
  endif()
endfunction()

if(STARCAL_HAVE_GOLDEN AND STARCAL_BARE_METAL)
  starcal_c_api_program(starcal_fw_c_api c_api_golden.c)
  target_compile_definitions(starcal_fw_c_api PRIVATE ${STARCAL_FW_KINDS})
  add_test(NAME c_api.firmware_golden COMMAND starcal_fw_c_api)
  set_tests_properties(c_api.firmware_golden PROPERTIES PASS_REGULAR_EXPRESSION "[1-9][0-9]* passed, 0 failed" TIMEOUT 120)
  add_test(NAME c_api.firmware_symbols
    COMMAND ${CMAKE_COMMAND} -DNM=${CMAKE_NM} -DIMAGE=$<TARGET_FILE:starcal_fw_c_api> -P ${STARCAL_FW_DIR}/check-symbols.cmake)

  starcal_c_api_program(starcal_fw_c_api_placed c_api_placed.c golden/placed_f32.c)
  add_test(NAME c_api.table_section_runs COMMAND starcal_fw_c_api_placed)
  set_tests_properties(c_api.table_section_runs PROPERTIES PASS_REGULAR_EXPRESSION "16 passed, 0 failed" TIMEOUT 60)
  add_test(NAME c_api.table_section
    COMMAND ${CMAKE_COMMAND} -DOBJDUMP=${CMAKE_OBJDUMP} -DIMAGE=$<TARGET_FILE:starcal_fw_c_api_placed>
            -DSYMBOL=starcal_placed_table_f32 -DSECTION=.starcal_tables -DALIGN=64
            -P ${STARCAL_FW_DIR}/check-section.cmake)
endif()

if(STARCAL_HAVE_GOLDEN AND NOT CMAKE_CROSSCOMPILING)
  starcal_c_api_program(starcal_c_api_pure_c c_api_golden.c)
  target_compile_definitions(starcal_c_api_pure_c PRIVATE STARCAL_GOLDEN_F64=1 STARCAL_GOLDEN_F32=1 STARCAL_GOLDEN_FIXED=1)
  add_test(NAME c_api.pure_c_golden COMMAND starcal_c_api_pure_c)
  set_tests_properties(c_api.pure_c_golden PROPERTIES PASS_REGULAR_EXPRESSION "[1-9][0-9]* passed, 0 failed")
endif()
