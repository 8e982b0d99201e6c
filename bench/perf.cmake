# Per-star correction benchmarks, the peers, and the deterministic
# counts. Included from bench/CMakeLists.txt (which also holds the fitter
# benchmark, starcal_bench_fitter). Run everything with
#   cmake --workflow --preset bench        (cmake/presets/bench.json)
# which leaves build/bench/bench/summary.json.
find_package(benchmark REQUIRED)
find_package(OpenCV REQUIRED COMPONENTS core calib3d)
find_package(Python3 REQUIRED COMPONENTS Interpreter)
find_program(STARCAL_VALGRIND valgrind)

set(STARCAL_BENCH_MARCH "native" CACHE STRING "-march for the timed benchmark binary (the host)")
set(STARCAL_PERF_DIR ${CMAKE_CURRENT_LIST_DIR})
# What g++ needs to vectorise the float batch (docs/performance.md): no errno
# from sqrt, no trapping-math ordering constraints. Both are harmless for the
# flight code (it never reads errno nor traps on FP exceptions).
set(STARCAL_PERF_FLAGS -fno-math-errno -fno-trapping-math)

# The host build of the ground code that the bench links (the fitter benchmark
# measures it too).
# PUBLIC: every consumer (starcal, the benchmarks) must see the same Eigen
# alignment (EIGEN_MAX_ALIGN_BYTES follows -march), or struct layouts differ.
get_target_property(starcal_ground_libraries starcal_ground INTERFACE_LINK_LIBRARIES)
foreach(lib ${starcal_ground_libraries})
  target_compile_options(${lib} PUBLIC -march=${STARCAL_BENCH_MARCH})
  # GCC 12 reports its own AVX-512 intrinsics (the `__m512d __Y = __Y;` of
  # _mm512_undefined_pd, inlined into Eigen's packet code) as (maybe)
  # uninitialised: a false positive in the compiler's header, not ours, that
  # -Werror would turn into a failed bench build on an AVX-512 host.
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    target_compile_options(${lib} PRIVATE -Wno-maybe-uninitialized -Wno-uninitialized)
  endif()
endforeach()

add_executable(starcal_bench
  ${STARCAL_PERF_DIR}/bench_main.cpp
  ${STARCAL_PERF_DIR}/peak_flops.cpp
  ${STARCAL_PERF_DIR}/lookup_floor.cpp
  ${STARCAL_PERF_DIR}/fixture.cpp
  ${STARCAL_PERF_DIR}/opencv_peer.cpp
  ${STARCAL_PERF_DIR}/bench_peers.cpp
  ${STARCAL_PERF_DIR}/bench_starcal.cpp)
target_include_directories(starcal_bench PRIVATE ${STARCAL_PERF_DIR} ${OpenCV_INCLUDE_DIRS})
target_link_libraries(starcal_bench PRIVATE starcal::ground starcal::flight benchmark::benchmark ${OpenCV_LIBS})
target_compile_features(starcal_bench PRIVATE cxx_std_20)
if(EXISTS ${PROJECT_SOURCE_DIR}/ground/table/table_writer.cpp)
  target_compile_definitions(starcal_bench PRIVATE STARCAL_HAVE_PACK_TABLE)
endif()
target_compile_options(starcal_bench PRIVATE -march=${STARCAL_BENCH_MARCH} ${STARCAL_PERF_FLAGS}
  -Wall -Wextra -Wno-deprecated-enum-enum-conversion)

# Instruction counting drivers: the flight runtime alone (no Eigen, no OpenCV),
# built twice: with FMA (x86-64-v3) and without (x86-64 baseline, SSE2).
# valgrind 3.19 does not decode AVX-512, hence no -march=native here.
foreach(variant v3 base)
  if(variant STREQUAL "v3")
    set(march x86-64-v3)
  else()
    set(march x86-64)
  endif()
  add_executable(starcal_count_${variant} ${STARCAL_PERF_DIR}/count_driver.cpp)
  target_link_libraries(starcal_count_${variant} PRIVATE starcal::flight)
  target_compile_features(starcal_count_${variant} PRIVATE cxx_std_17)
  target_compile_options(starcal_count_${variant} PRIVATE -march=${march} ${STARCAL_PERF_FLAGS} -Wall -Wextra)
endforeach()

# ---- the runs, as ctest tests with the label "bench", in order -------------
set(STARCAL_BENCH_OUT ${CMAKE_CURRENT_BINARY_DIR})
set(STARCAL_BENCH_REPS 9 CACHE STRING "Google Benchmark repetitions (the summary takes medians)")

add_test(NAME bench.timings
  COMMAND starcal_bench --starcal_out_dir=${STARCAL_BENCH_OUT}
          --benchmark_repetitions=${STARCAL_BENCH_REPS} --benchmark_report_aggregates_only=true
          --benchmark_min_time=0.05
          --benchmark_out=${STARCAL_BENCH_OUT}/gbench.json --benchmark_out_format=json)
set_tests_properties(bench.timings PROPERTIES LABELS bench FIXTURES_SETUP bench_timings)

if(TARGET starcal_bench_fitter)
  add_test(NAME bench.fitter
    COMMAND starcal_bench_fitter --benchmark_filter=^BM_FitCampaign30x30/ --benchmark_repetitions=3 --benchmark_report_aggregates_only=true
            --benchmark_out=${STARCAL_BENCH_OUT}/gbench_fitter.json --benchmark_out_format=json)
  set_tests_properties(bench.fitter PROPERTIES LABELS bench FIXTURES_SETUP bench_fitter
                       FAIL_REGULAR_EXPRESSION "Failed to match any benchmarks")
endif()

if(STARCAL_VALGRIND)
  add_test(NAME bench.callgrind
    COMMAND ${Python3_EXECUTABLE} ${STARCAL_PERF_DIR}/run_callgrind.py --out ${STARCAL_BENCH_OUT}/callgrind.json
            --tables ${STARCAL_BENCH_OUT}
            --driver v3=$<TARGET_FILE:starcal_count_v3> --driver base=$<TARGET_FILE:starcal_count_base>)
  set_tests_properties(bench.callgrind PROPERTIES LABELS bench FIXTURES_REQUIRED bench_timings
                       FIXTURES_SETUP bench_callgrind)
endif()

add_test(NAME bench.summary
  COMMAND ${Python3_EXECUTABLE} ${STARCAL_PERF_DIR}/make_summary.py --dir ${STARCAL_BENCH_OUT}
          --out ${STARCAL_BENCH_OUT}/summary.json)
set_tests_properties(bench.summary PROPERTIES LABELS bench
                     FIXTURES_REQUIRED "bench_timings;bench_fitter;bench_callgrind")

add_test(NAME bench.table
  COMMAND ${Python3_EXECUTABLE} ${STARCAL_PERF_DIR}/perf_table.py ${STARCAL_BENCH_OUT}/summary.json --no-readme)
set_tests_properties(bench.table PROPERTIES LABELS bench DEPENDS bench.summary)
