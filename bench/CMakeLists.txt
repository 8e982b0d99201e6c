# Benchmarks (Google Benchmark). Built only with -DSTARCAL_BUILD_BENCH=ON.
find_package(benchmark REQUIRED)

# The ground fitter end to end on a 30 x 30-node, 50-frames-per-node campaign.
add_executable(starcal_bench_fitter bench_fitter.cpp)
target_link_libraries(starcal_bench_fitter PRIVATE starcal::ground benchmark::benchmark_main)
target_compile_options(starcal_bench_fitter PRIVATE -Wall -Wextra)

# Recalibration from identified stars on 25 000 to 100 000 observation rows.
add_executable(starcal_bench_recalibrate bench_recalibrate.cpp)
target_link_libraries(starcal_bench_recalibrate PRIVATE starcal::ground benchmark::benchmark_main)
target_compile_options(starcal_bench_recalibrate PRIVATE -Wall -Wextra)

# Per-star correction benchmarks, peers, callgrind counts, summary.json.
include(${CMAKE_CURRENT_SOURCE_DIR}/perf.cmake)
