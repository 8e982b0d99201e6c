# Writes a C++ source that returns a text file's bytes, so that the binary
# carries the file and runs without the source tree:
#
#   cmake -DINPUT=<text file> -DOUTPUT=<.cpp> -DFUNCTION=<qualified name> -P embed_text.cmake
#
# FUNCTION is declared `std::string_view FUNCTION()` by the caller's header,
# e.g. starcal::ground::bright_star_list_csv. The text must be printable
# ASCII (and line ends): what a committed CSV holds.
cmake_minimum_required(VERSION 3.25)
file(READ ${INPUT} text)
if(NOT text MATCHES "^[ -~\n\r\t]*$")
  message(FATAL_ERROR "${INPUT}: holds bytes that are not printable ASCII")
endif()
string(REPLACE "\\" "\\\\" text "${text}")
string(REPLACE "\"" "\\\"" text "${text}")
string(REPLACE "\r" "\\r" text "${text}")
string(REPLACE "\t" "\\t" text "${text}")
string(REPLACE "\n" "\\n\"\n    \"" text "${text}")
string(REGEX MATCH "^(.*)::([^:]+)$" _ "${FUNCTION}")
set(ns ${CMAKE_MATCH_1})
set(name ${CMAKE_MATCH_2})
get_filename_component(input_name ${INPUT} NAME)
file(WRITE ${OUTPUT}.tmp
  "// Generated at build time from ${input_name} by embed_text.cmake: do not edit.\n"
  "#include <string_view>\n\n"
  "namespace ${ns} {\n\n"
  "std::string_view ${name}() {\n"
  "  static constexpr char text[] =\n    \"${text}\";\n"
  "  return std::string_view(text, sizeof text - 1);\n"
  "}\n\n"
  "}  // namespace ${ns}\n")
file(COPY_FILE ${OUTPUT}.tmp ${OUTPUT} ONLY_IF_DIFFERENT)
file(REMOVE ${OUTPUT}.tmp)
