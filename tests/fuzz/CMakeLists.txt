# libFuzzer targets. Added from tests/CMakeLists.txt when
# STARCAL_BUILD_FUZZ is ON; run by `cmake --workflow --preset fuzz`.
#
# Each target compiles the code under test into itself with
# -fsanitize=fuzzer,address,undefined, so nothing else in the tree needs to be
# built or instrumented. Each gets a ctest (label `fuzz`) that runs it for
# STARCAL_FUZZ_SECONDS from the seed corpus in tests/corpus/<name>/ (read-only;
# new inputs go to the build tree) and fails on any crash, sanitizer report,
# leak, slow input (hang) or memory blow-up; and a ctest (label `fuzz`) that
# replays the seeds and the committed regression inputs once.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "STARCAL_BUILD_FUZZ needs clang++ (libFuzzer); use the `fuzz` preset")
endif()

set(STARCAL_FUZZ_SECONDS 60 CACHE STRING "Seconds each fuzzer runs in its ctest")
set(STARCAL_FUZZ_INPUT_TIMEOUT 10 CACHE STRING "Seconds one input may take before it counts as a hang")
set(STARCAL_FUZZ_RSS_MB 2048 CACHE STRING "Memory limit (MB) of one fuzzer process")
set(STARCAL_FUZZ_KEEP_CORPUS "" CACHE PATH
    "Folder of corpora kept from run to run (<folder>/<target>); empty: a fresh corpus in the build tree each run")

set(STARCAL_FUZZ_FLAGS -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer -g -O1)
set(STARCAL_CORPUS_DIR ${CMAKE_CURRENT_SOURCE_DIR}/../corpus)

add_custom_target(starcal_fuzzers)

# starcal_add_fuzzer(NAME <target> CORPUS <dir under tests/corpus> SOURCES ... [LIBS ...])
function(starcal_add_fuzzer)
  cmake_parse_arguments(F "" "NAME;CORPUS;MAX_LEN;DICT" "SOURCES;LIBS" ${ARGN})
  add_executable(${F_NAME} ${F_SOURCES})
  target_compile_options(${F_NAME} PRIVATE ${STARCAL_FUZZ_FLAGS} -Wall -Wextra)
  target_link_options(${F_NAME} PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_libraries(${F_NAME} PRIVATE ${F_LIBS})
  add_dependencies(starcal_fuzzers ${F_NAME})
  set(seeds ${STARCAL_CORPUS_DIR}/${F_CORPUS})
  set(work ${CMAKE_CURRENT_BINARY_DIR}/run-${F_NAME})
  set(max_len "")
  if(F_MAX_LEN)
    set(max_len -DMAX_LEN=${F_MAX_LEN})
  endif()
  if(F_DICT)
    list(APPEND max_len -DDICT=${CMAKE_CURRENT_SOURCE_DIR}/${F_DICT})
  endif()
  if(STARCAL_FUZZ_KEEP_CORPUS)
    list(APPEND max_len -DKEEP=${STARCAL_FUZZ_KEEP_CORPUS})
  endif()
  add_test(NAME fuzz.${F_NAME}
    COMMAND ${CMAKE_COMMAND}
      -DFUZZER=$<TARGET_FILE:${F_NAME}> -DNAME=${F_NAME} -DSEEDS=${seeds} -DWORK=${work}
      -DSECONDS=${STARCAL_FUZZ_SECONDS} -DINPUT_TIMEOUT=${STARCAL_FUZZ_INPUT_TIMEOUT}
      -DRSS_MB=${STARCAL_FUZZ_RSS_MB} -DSUMMARY=${CMAKE_CURRENT_BINARY_DIR}/summary-${F_NAME}.txt ${max_len}
      -P ${CMAKE_CURRENT_SOURCE_DIR}/run_fuzzer.cmake)
  math(EXPR limit "${STARCAL_FUZZ_SECONDS} + 180")
  set_tests_properties(fuzz.${F_NAME} PROPERTIES LABELS fuzz TIMEOUT ${limit})
  # Replay the seeds and every committed regression input once (-runs=0).
  add_test(NAME fuzz.${F_NAME}.replay
    COMMAND ${CMAKE_COMMAND}
      -DFUZZER=$<TARGET_FILE:${F_NAME}> -DNAME=${F_NAME} -DSEEDS=${seeds} -DWORK=${work}-replay
      -DREPLAY=ON -DINPUT_TIMEOUT=${STARCAL_FUZZ_INPUT_TIMEOUT} -DRSS_MB=${STARCAL_FUZZ_RSS_MB}
      -P ${CMAKE_CURRENT_SOURCE_DIR}/run_fuzzer.cmake)
  set_tests_properties(fuzz.${F_NAME}.replay PROPERTIES LABELS fuzz TIMEOUT 300)
endfunction()

# Campaign / apply CSV reader (ground/io/csv.cpp), strict numeric parse.
set(csv_src ${PROJECT_SOURCE_DIR}/ground/io/csv.cpp ${PROJECT_SOURCE_DIR}/ground/io/input_file.cpp
    ${PROJECT_SOURCE_DIR}/ground/io/input_error.cpp ${PROJECT_SOURCE_DIR}/ground/io/column_names.cpp)
set(csv_main ${PROJECT_SOURCE_DIR}/ground/io/csv.cpp)
if(STARCAL_BUILD_GROUND AND EXISTS ${csv_main})
  starcal_add_fuzzer(NAME fuzz_csv CORPUS csv
    SOURCES fuzz_csv.cpp ${csv_src}
    LIBS starcal::flight)
  target_include_directories(fuzz_csv PRIVATE ${PROJECT_SOURCE_DIR}/ground/io/include)
  target_compile_features(fuzz_csv PRIVATE cxx_std_20)
endif()

# The whole campaign parse from text (CSV + lattice + robust node averages).
set(campaign_src ${PROJECT_SOURCE_DIR}/ground/core/campaign.cpp)
if(STARCAL_BUILD_GROUND AND EXISTS ${csv_main} AND EXISTS ${campaign_src})
  find_package(Eigen3 3.4 REQUIRED NO_MODULE)
  find_package(nlohmann_json 3 REQUIRED)
  starcal_add_fuzzer(NAME fuzz_campaign CORPUS campaign
    SOURCES fuzz_campaign.cpp ${csv_src} ${campaign_src}
    LIBS starcal::flight Eigen3::Eigen nlohmann_json::nlohmann_json)
  target_include_directories(fuzz_campaign PRIVATE ${PROJECT_SOURCE_DIR}/ground/io/include
                             ${PROJECT_SOURCE_DIR}/ground/core/include)
  target_compile_features(fuzz_campaign PRIVATE cxx_std_20)
endif()

# Flight table loader, all three runtime scalars, and the corrector on what it accepts.
if(EXISTS ${PROJECT_SOURCE_DIR}/flight/include/starcal/flight/table_decoder.hpp)
  starcal_add_fuzzer(NAME fuzz_table CORPUS table DICT fuzz_table.dict
    SOURCES fuzz_table.cpp
    LIBS starcal::flight)
  target_compile_features(fuzz_table PRIVATE cxx_std_17)
  target_include_directories(fuzz_table PRIVATE ${PROJECT_SOURCE_DIR}/tests)
  # Differential: the same table in double, float and FixedPx must get the
  # same load decision, the same status bits and vectors within the scalar
  # bounds (same seeds and dictionary).
  starcal_add_fuzzer(NAME fuzz_table_diff CORPUS table DICT fuzz_table.dict
    SOURCES fuzz_table_diff.cpp
    LIBS starcal::flight)
  target_compile_features(fuzz_table_diff PRIVATE cxx_std_17)
  target_include_directories(fuzz_table_diff PRIVATE ${PROJECT_SOURCE_DIR}/tests)
endif()
