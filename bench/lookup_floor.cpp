// The lookup floor of the frame batch, MEASURED: the cost of the
// table loads one star of flight::correct_frame needs, with no arithmetic
// beyond summing them. Pass 1 of the frame reads, per star and through a
// data-dependent index, one 32-bit grid entry, one split edge (a/b pair and
// c) and five x/y coefficient pairs of its cell; a vector unit does that with
// gathers, whose cost per element dwarfs the FLOPs (docs/performance.md).
// Same table sizes as a 10 x 10 mesh on a 1024-px detector at capacity 16,
// indices from the same LCG stream for every run.
#include <benchmark/benchmark.h>

#include <cstdint>
#include <cstring>
#include <memory>

#include "flight_access.hpp"

namespace {

constexpr int kGrid = 129 * 129;
constexpr int kEdges = 2 * 16 * 15;
constexpr int kCells = 81;
constexpr int kWords = 12;

struct LookupTables {
  std::uint32_t grid[kGrid];
  float edge_ab[2 * kEdges];
  float edge_c[kEdges];
  float cell_words[kCells * kWords];
  std::int32_t bin[starcal::bench::kBatch];
  float out[starcal::bench::kBatch];
};

inline float pair_sum(const float* w, std::int32_t i) {
  std::uint64_t both = 0;
  std::memcpy(&both, &w[i], sizeof both);
  const std::uint32_t lo = static_cast<std::uint32_t>(both), hi = static_cast<std::uint32_t>(both >> 32);
  float a = 0, b = 0;
  std::memcpy(&a, &lo, sizeof a);
  std::memcpy(&b, &hi, sizeof b);
  return a + b;
}

__attribute__((noinline)) void gather_pass(const LookupTables* __restrict t, float* __restrict out, int n) {
  for (int k = 0; k < n; ++k) {
    const std::uint32_t e = t->grid[t->bin[k]];
    const std::int32_t edge = static_cast<std::int32_t>(e >> 17);
    const std::int32_t c = static_cast<std::int32_t>(e & 0x7Fu) * kWords;
    float s = pair_sum(t->edge_ab, 2 * edge) + t->edge_c[edge];
    for (int m = 0; m < 10; m += 2) s += pair_sum(t->cell_words, c + m);
    out[k] = s;
  }
}

void lookup_floor(benchmark::State& state) {
  auto t = std::make_unique<LookupTables>();
  std::uint64_t lcg = 0x9E3779B97F4A7C15ULL;
  auto next = [&lcg] {
    lcg = lcg * 6364136223846793005ULL + 1442695040888963407ULL;
    return static_cast<std::uint32_t>(lcg >> 33);
  };
  for (auto& g : t->grid) g = ((next() % kEdges) << 17) | (next() % kCells);
  for (auto& v : t->edge_ab) v = static_cast<float>(next() % 100);
  for (auto& v : t->edge_c) v = static_cast<float>(next() % 100);
  for (auto& v : t->cell_words) v = static_cast<float>(next() % 100);
  for (auto& b : t->bin) b = static_cast<std::int32_t>(next() % kGrid);
  for (auto _ : state) {
    gather_pass(t.get(), t->out, starcal::bench::kBatch);
    benchmark::DoNotOptimize(t->out);
    benchmark::ClobberMemory();
  }
  state.counters["stars"] = starcal::bench::kBatch;
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()) * starcal::bench::kBatch);
}

}  // namespace

BENCHMARK(lookup_floor)->Name("floor/lookup/f32");
