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
