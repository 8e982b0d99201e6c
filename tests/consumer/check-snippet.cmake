# Fails unless README contains SNIPPET's text (its lines after the leading
# comment block) verbatim. ctest driver: cmake -DREADME=... -DSNIPPET=... -P check-snippet.cmake
cmake_minimum_required(VERSION 3.25)
file(READ ${README} readme)
file(READ ${SNIPPET} snippet)
string(REGEX REPLACE "^(#[^\n]*\n)+" "" body "${snippet}")
string(FIND "${readme}" "${body}" at)
if(at EQUAL -1)
  message(FATAL_ERROR "${README} does not show ${SNIPPET} verbatim; it should contain:\n${body}")
endif()
message(STATUS "${README} shows ${SNIPPET}")
