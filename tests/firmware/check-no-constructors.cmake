# Fails when an object or archive has static constructors: any .init_array,
# .preinit_array or .ctors section (what a global with a constructor, or a
# function-local static with a dynamic initialiser at namespace scope, emits).
# ctest driver: cmake -DOBJDUMP=<objdump> -DOBJECT=<.o or .a> -P check-no-constructors.cmake
cmake_minimum_required(VERSION 3.25)
foreach(v OBJDUMP OBJECT)
  if(NOT DEFINED ${v})
    message(FATAL_ERROR "check-no-constructors.cmake: ${v} is not set")
  endif()
endforeach()
execute_process(COMMAND ${OBJDUMP} -h ${OBJECT} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "${OBJDUMP} -h ${OBJECT} failed: ${err}")
endif()
if(NOT out MATCHES "\\.text")
  message(FATAL_ERROR "no sections read from ${OBJECT}")
endif()
if(out MATCHES "(\\.init_array|\\.preinit_array|\\.ctors)[^ \t\n]*")
  message(FATAL_ERROR "${OBJECT}: static constructors (${CMAKE_MATCH_0})")
endif()
message(STATUS "${OBJECT}: no .init_array, .preinit_array or .ctors sections")
