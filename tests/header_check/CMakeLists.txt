# Header self-containment: every common/ and flight/ header compiled
# ALONE, and all of them together, with g++ and with clang++, under the
# flight flags (-std=c++17 -fno-exceptions -fno-rtti -Wall -Wextra
# -Wconversion -Wshadow -Werror). Each compiler is a ctest
# (header_check.g++, header_check.clang++); `cmake --build . --target
# starcal_header_check` runs the same checks as a build step.
file(GLOB_RECURSE STARCAL_CHECKED_HEADERS CONFIGURE_DEPENDS
  ${PROJECT_SOURCE_DIR}/common/include/*.hpp
  ${PROJECT_SOURCE_DIR}/flight/include/*.hpp)
list(SORT STARCAL_CHECKED_HEADERS)
string(JOIN "|" STARCAL_HC_HEADERS ${STARCAL_CHECKED_HEADERS})
set(STARCAL_HC_INCLUDES "${PROJECT_SOURCE_DIR}/common/include|${PROJECT_SOURCE_DIR}/flight/include")

set(STARCAL_HC_COMMANDS "")
foreach(cxx g++ clang++)
  string(MAKE_C_IDENTIFIER "${cxx}" cxx_id)
  find_program(STARCAL_HC_${cxx_id} NAMES ${cxx})
  if(NOT STARCAL_HC_${cxx_id})
    message(STATUS "header check: ${cxx} not found, its check is skipped")
    continue()
  endif()
  set(cmd ${CMAKE_COMMAND}
    -DCOMPILER=${STARCAL_HC_${cxx_id}}
    "-DHEADERS=${STARCAL_HC_HEADERS}"
    "-DINCLUDES=${STARCAL_HC_INCLUDES}"
    -DWORK=${CMAKE_CURRENT_BINARY_DIR}/${cxx_id}
    -P ${CMAKE_CURRENT_SOURCE_DIR}/check_headers.cmake)
  add_test(NAME header_check.${cxx} COMMAND ${cmd})
  set_tests_properties(header_check.${cxx} PROPERTIES LABELS header_check TIMEOUT 600)
  list(APPEND STARCAL_HC_COMMANDS COMMAND ${cmd})
endforeach()
if(STARCAL_HC_COMMANDS)
  add_custom_target(starcal_header_check ${STARCAL_HC_COMMANDS}
    COMMENT "Compiling every flight/common header alone and together (g++, clang++)" VERBATIM)
endif()

# No function of common/ or flight/ longer than 80 lines (see the script).
string(JOIN "|" STARCAL_FL_FILES ${STARCAL_CHECKED_HEADERS} ${PROJECT_SOURCE_DIR}/flight/src/starcal_c.cpp)
add_test(NAME header_check.function_length
  COMMAND ${CMAKE_COMMAND} "-DFILES=${STARCAL_FL_FILES}" -DMAX_LINES=80
          -P ${CMAKE_CURRENT_SOURCE_DIR}/check_function_length.cmake)
set_tests_properties(header_check.function_length PROPERTIES LABELS header_check)

# No function of ground/ longer than 80 lines either (every .cpp and .hpp
# under ground/, new files included).
file(GLOB_RECURSE STARCAL_GROUND_FL_SOURCES CONFIGURE_DEPENDS
  ${PROJECT_SOURCE_DIR}/ground/*.cpp
  ${PROJECT_SOURCE_DIR}/ground/*.hpp)
list(SORT STARCAL_GROUND_FL_SOURCES)
string(JOIN "|" STARCAL_GROUND_FL_FILES ${STARCAL_GROUND_FL_SOURCES})
add_test(NAME header_check.ground_function_length
  COMMAND ${CMAKE_COMMAND} "-DFILES=${STARCAL_GROUND_FL_FILES}" -DMAX_LINES=80
          -P ${CMAKE_CURRENT_SOURCE_DIR}/check_function_length.cmake)
set_tests_properties(header_check.ground_function_length PROPERTIES LABELS header_check)
