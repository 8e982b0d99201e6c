# cmake -DHEADER=starcal_version.h -DVERSION=<project version> -P check-version.cmake
# Fails unless the version macros of the header are the project version
# (MAJOR.MINOR.PATCH and the string).
file(READ "${HEADER}" text)
foreach(part MAJOR MINOR PATCH)
  if(NOT text MATCHES "#define STARCAL_VERSION_${part} ([0-9]+)")
    message(FATAL_ERROR "${HEADER}: no STARCAL_VERSION_${part}")
  endif()
  set(${part} ${CMAKE_MATCH_1})
endforeach()
if(NOT text MATCHES "#define STARCAL_VERSION_STRING \"([^\"]*)\"")
  message(FATAL_ERROR "${HEADER}: no STARCAL_VERSION_STRING")
endif()
set(string ${CMAKE_MATCH_1})
if(NOT "${MAJOR}.${MINOR}.${PATCH}" STREQUAL "${VERSION}" OR NOT string STREQUAL "${VERSION}")
  message(FATAL_ERROR "${HEADER}: version ${MAJOR}.${MINOR}.${PATCH} (string \"${string}\") but the project is ${VERSION}")
endif()
message(STATUS "starcal_version.h is ${VERSION}")
