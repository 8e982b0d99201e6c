# Consumer examples: a firmware project takes the flight runtime by
# add_subdirectory or by find_package(starcal) after `cmake --install`.
# Each way is proven by a ctest that configures, builds and runs the example.
foreach(mode subdir package)
  add_test(NAME consumer.${mode}
    COMMAND ${CMAKE_COMMAND} -DMODE=${mode} -DSTARCAL_SOURCE_DIR=${PROJECT_SOURCE_DIR}
            -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/${mode} -DGENERATOR=${CMAKE_GENERATOR}
            -DCXX=${CMAKE_CXX_COMPILER} -P ${CMAKE_CURRENT_SOURCE_DIR}/run-consumer.cmake)
  set_tests_properties(consumer.${mode} PROPERTIES TIMEOUT 300 LABELS consumer)
endforeach()

# The vendored C firmware project (tests/consumer/firmware) cross-built with
# toolchains/cortex-m7.cmake and run under QEMU; its table comes from the
# starcal CLI, so the test needs the ground build.
find_program(STARCAL_ARM_GCC arm-none-eabi-gcc)
find_program(STARCAL_QEMU_ARM qemu-system-arm)
if(TARGET starcal AND STARCAL_ARM_GCC AND STARCAL_QEMU_ARM)
  add_test(NAME consumer.firmware
    COMMAND ${CMAKE_COMMAND} -DMODE=firmware -DSTARCAL_SOURCE_DIR=${PROJECT_SOURCE_DIR}
            -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/firmware -DGENERATOR=${CMAKE_GENERATOR}
            -DCXX=${CMAKE_CXX_COMPILER} -DCC=${CMAKE_C_COMPILER} -DSTARCAL_CLI=$<TARGET_FILE:starcal>
            -P ${CMAKE_CURRENT_SOURCE_DIR}/run-consumer.cmake)
  set_tests_properties(consumer.firmware PROPERTIES TIMEOUT 300 LABELS consumer)
else()
  message(STATUS "consumer.firmware skipped: needs the starcal CLI, arm-none-eabi-gcc and qemu-system-arm")
endif()

# README's firmware snippet is the firmware example's CMakeLists.txt, verbatim.
add_test(NAME consumer.readme_snippet
  COMMAND ${CMAKE_COMMAND} -DREADME=${PROJECT_SOURCE_DIR}/README.md
          -DSNIPPET=${CMAKE_CURRENT_SOURCE_DIR}/firmware/CMakeLists.txt -P ${CMAKE_CURRENT_SOURCE_DIR}/check-snippet.cmake)

if(TARGET starcal)
  add_test(NAME export_c.links_once
    COMMAND ${CMAKE_COMMAND} -DSTARCAL_CLI=$<TARGET_FILE:starcal> -DSTARCAL_SOURCE_DIR=${PROJECT_SOURCE_DIR}
            -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/export_c -DCC=${CMAKE_C_COMPILER} -DCXX=${CMAKE_CXX_COMPILER}
            -DNM=${CMAKE_NM} -P ${CMAKE_CURRENT_SOURCE_DIR}/link-export-c.cmake)
  set_tests_properties(export_c.links_once PROPERTIES TIMEOUT 120)
endif()

# The export-c header is C89, and its NAME_REQUIRE_CAPACITY stops the build of
# a firmware file whose store is too small for the table: compiled as C89
# (-pedantic -Werror), C11 and C++17 against the golden f32 table (10 x 10
# nodes), once with a store that holds it and once with one node too few
# (that compile must fail, with the macro's message). An impossible capacity
# template argument stops the build with the runtime's static_assert message.
if(CMAKE_C_COMPILER_ID MATCHES "GNU|Clang" AND EXISTS ${PROJECT_SOURCE_DIR}/tests/firmware/golden/table_f32.h)
  set(_cap_src ${CMAKE_CURRENT_SOURCE_DIR}/export_c/capacity_check.c)
  set(_cap_inc -I${PROJECT_SOURCE_DIR}/tests/firmware)
  set(_cap_c89 ${CMAKE_C_COMPILER} -std=c89 -pedantic -Wall -Wextra -Werror -fsyntax-only ${_cap_inc})
  set(_cap_c11 ${CMAKE_C_COMPILER} -std=c11 -pedantic -Wall -Wextra -Werror -fsyntax-only ${_cap_inc})
  set(_cap_cxx ${CMAKE_CXX_COMPILER} -x c++ -std=c++17 -pedantic -Wall -Wextra -Werror -fsyntax-only ${_cap_inc})
  foreach(lang c89 c11 cxx)
    add_test(NAME export_c.capacity_fits_${lang} COMMAND ${_cap_${lang}} -DSTORE_NODES=10 ${_cap_src})
    add_test(NAME export_c.capacity_too_small_${lang} COMMAND ${_cap_${lang}} -DSTORE_NODES=9 ${_cap_src})
  endforeach()
  set_tests_properties(export_c.capacity_too_small_c89 PROPERTIES
    PASS_REGULAR_EXPRESSION "starcal_golden_table_f32_mesh_exceeds_the_store_capacity")
  set_tests_properties(export_c.capacity_too_small_c11 export_c.capacity_too_small_cxx PROPERTIES
    PASS_REGULAR_EXPRESSION "starcal_golden_table_f32: the table's mesh exceeds the store capacity")
  foreach(nodes 1 200)
    add_test(NAME export_c.bad_capacity_${nodes}
      COMMAND ${CMAKE_CXX_COMPILER} -std=c++17 -fsyntax-only -DSTORE_NODES=${nodes}
              -I${PROJECT_SOURCE_DIR}/flight/include -I${PROJECT_SOURCE_DIR}/common/include
              ${CMAKE_CURRENT_SOURCE_DIR}/export_c/bad_capacity.cpp)
  endforeach()
  set_tests_properties(export_c.bad_capacity_1 PROPERTIES
    PASS_REGULAR_EXPRESSION "static assertion failed[^\n]*starcal capacity[^\n]*must be at least 2")
  set_tests_properties(export_c.bad_capacity_200 PROPERTIES
    PASS_REGULAR_EXPRESSION "static assertion failed[^\n]*starcal capacity[^\n]*must be at most 128")
endif()

# The public structs of starcal.h carry no hidden padding (-Wpadded), in C99
# and in C++ (where the same header is included).
if(CMAKE_C_COMPILER_ID MATCHES "GNU|Clang")
  add_test(NAME c_api.header_unpadded_c99
    COMMAND ${CMAKE_C_COMPILER} -std=c99 -pedantic -Wall -Wextra -Wpadded -Werror -fsyntax-only
            -I${PROJECT_SOURCE_DIR}/flight/include ${CMAKE_CURRENT_SOURCE_DIR}/c_header_check.c)
  add_test(NAME c_api.header_unpadded_cxx
    COMMAND ${CMAKE_CXX_COMPILER} -x c++ -std=c++17 -pedantic -Wall -Wextra -Wpadded -Werror -fsyntax-only
            -I${PROJECT_SOURCE_DIR}/flight/include ${CMAKE_CURRENT_SOURCE_DIR}/c_header_check.c)
endif()

# The C golden program built by a plain Makefile (tests/consumer/plain_make),
# then run: the flags docs/conventions.md lists are enough.
find_program(STARCAL_MAKE NAMES make gmake)
if(STARCAL_MAKE AND CMAKE_C_COMPILER_ID MATCHES "GNU|Clang" AND EXISTS ${PROJECT_SOURCE_DIR}/tests/firmware/golden/stars_f64.h)
  file(MAKE_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/plain_make)
  add_test(NAME consumer.plain_make
    COMMAND sh -c "'${STARCAL_MAKE}' -s -B -f '${CMAKE_CURRENT_SOURCE_DIR}/plain_make/Makefile' STARCAL='${PROJECT_SOURCE_DIR}' OUT=. CC='${CMAKE_C_COMPILER}' CXX='${CMAKE_CXX_COMPILER}' && ./c_api_golden"
    WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/plain_make)
  set_tests_properties(consumer.plain_make PROPERTIES PASS_REGULAR_EXPRESSION "[1-9][0-9]* passed, 0 failed" TIMEOUT 300
    LABELS consumer)
endif()
