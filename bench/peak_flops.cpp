// Peak floating-point rate of this CPU, MEASURED (the FLOP floor is
// flops_per_star / this rate, not a datasheet figure).
//
// The kernel keeps 12 independent chains of vector FMAs (acc = acc*m + a) in
// registers: enough chains to cover FMA latency x FMA ports on every current
// x86 core, so the loop runs at FMA throughput. An FMA counts as 2 FLOPs.
// Measured for 512-bit and 256-bit vectors, float and double; the summary
// takes the best of the widths as the machine's peak for each type.
#include <benchmark/benchmark.h>

#include <cstddef>
#include <cstdint>

namespace {

typedef float v16f __attribute__((vector_size(64)));
typedef float v8f __attribute__((vector_size(32)));
typedef double v8d __attribute__((vector_size(64)));
typedef double v4d __attribute__((vector_size(32)));

template <class V, class T>
void fma_peak(benchmark::State& state) {
  constexpr int kChains = 12;
  constexpr int kLanes = static_cast<int>(sizeof(V) / sizeof(T));
  constexpr std::int64_t kInner = 4096;
  V m, a, c0, c1, c2, c3, c4, c5, c6, c7, c8, c9, c10, c11;
  for (int l = 0; l < kLanes; ++l) {
    m[l] = T(0.999999);
    a[l] = T(1e-7);
    c0[l] = c1[l] = c2[l] = c3[l] = c4[l] = c5[l] = T(1);
    c6[l] = c7[l] = c8[l] = c9[l] = c10[l] = c11[l] = T(2);
  }
  asm volatile("" : "+v"(m), "+v"(a));
  for (auto _ : state) {
    for (std::int64_t i = 0; i < kInner; ++i) {
      // 12 independent chains, each contracted to one FMA; the empty asm keeps
      // every chain in a register and stops the compiler folding iterations.
      c0 = c0 * m + a; c1 = c1 * m + a; c2 = c2 * m + a; c3 = c3 * m + a;
      c4 = c4 * m + a; c5 = c5 * m + a; c6 = c6 * m + a; c7 = c7 * m + a;
      c8 = c8 * m + a; c9 = c9 * m + a; c10 = c10 * m + a; c11 = c11 * m + a;
      asm volatile("" : "+v"(c0), "+v"(c1), "+v"(c2), "+v"(c3), "+v"(c4), "+v"(c5));
      asm volatile("" : "+v"(c6), "+v"(c7), "+v"(c8), "+v"(c9), "+v"(c10), "+v"(c11));
    }
  }
  V s = c0 + c1 + c2 + c3 + c4 + c5 + c6 + c7 + c8 + c9 + c10 + c11;
  benchmark::DoNotOptimize(s);
  const double flops_per_iter = 2.0 * kChains * kLanes * static_cast<double>(kInner);
  state.counters["gflop_per_s"] =
      benchmark::Counter(flops_per_iter * 1e-9, benchmark::Counter::kIsIterationInvariantRate);
  state.counters["lanes"] = kLanes;
}

}  // namespace

BENCHMARK(fma_peak<v16f, float>)->Name("peak/fma/f32/512bit");
BENCHMARK(fma_peak<v8f, float>)->Name("peak/fma/f32/256bit");
BENCHMARK(fma_peak<v8d, double>)->Name("peak/fma/f64/512bit");
BENCHMARK(fma_peak<v4d, double>)->Name("peak/fma/f64/256bit");
