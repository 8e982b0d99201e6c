// Instruction-counting driver, flight runtime only: loads a packed
// table through TableStore and corrects N stars, one per call ("call") or in
// flight::correct_batch calls of 1024 ("batch"), or flight::correct_frame
// calls of 1024 ("frame", the vectorised SoA batch), or one per call with the
// optics of a frame at 31.5 °C ("thermal": flight::optics_at once, then
// correct_star(table, frame, x, y)), or one per call with the star's σ
// ("weighted": correct_star_weighted). Run under callgrind with N
// and 2N by bench/run_callgrind.py: the difference / N is the per-star cost
// with every fixed cost (start-up, load, input generation) removed.
//
//   starcal_count_{v3,base} call|batch|frame|thermal|weighted f64|f32|fixed TABLE.bin N
//
// Inputs: a fixed LCG over the detector (the same sequence for every run), so
// counts are exactly reproducible.
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <vector>

#include "flight_access.hpp"

namespace {

using starcal::bench::Result;
using starcal::bench::Store;
using starcal::bench::Table;

template <typename S>
__attribute__((noinline)) std::uint64_t run_calls(const Table<S>& t, const S* x, const S* y, std::size_t n) {
  std::uint64_t acc = 0;
  for (std::size_t k = 0; k < n; ++k) {
    const Result<S> r = starcal::flight::correct_star(t, x[k], y[k]);
    acc += r.status;
    asm volatile("" : : "r"(&r) : "memory");
  }
  return acc;
}

template <typename S>
__attribute__((noinline)) std::uint64_t run_batches(const Table<S>& t, const S* x, const S* y, std::size_t n,
                                                    Result<S>* out) {
  std::uint64_t acc = 0;
  for (std::size_t k = 0; k < n; k += 1024) {
    const std::size_t m = n - k < 1024 ? n - k : 1024;
    acc += starcal::flight::correct_batch(t, x + k, y + k, m, out);
    asm volatile("" : : "r"(out) : "memory");
  }
  return acc;
}

template <typename S>
__attribute__((noinline)) std::uint64_t run_frames(const Table<S>& t, const S* x, const S* y, std::size_t n,
                                                   starcal::flight::StarFrame<S, 1024>& out) {
  std::uint64_t acc = 0;
  for (std::size_t k = 0; k < n; k += 1024) {
    const std::size_t m = n - k < 1024 ? n - k : 1024;
    acc += starcal::flight::correct_frame(t, x + k, y + k, m, out);
    asm volatile("" : : "r"(&out) : "memory");
  }
  return acc;
}

/// One star per call with the optics of a frame (frame_optics.hpp), made
/// once for all the stars: what the temperature model costs per star.
template <typename S>
__attribute__((noinline)) std::uint64_t run_thermal_calls(const Table<S>& t, const starcal::flight::FrameOptics<S>& o,
                                                          const S* x, const S* y, std::size_t n) {
  std::uint64_t acc = 0;
  for (std::size_t k = 0; k < n; ++k) {
    const Result<S> r = starcal::flight::correct_star(t, o, x[k], y[k]);
    acc += r.status;
    asm volatile("" : : "r"(&r) : "memory");
  }
  return acc;
}

/// One star per call with its σ (flight::correct_star_weighted): on a table
/// with and without the star-weight block, what the σ lookup adds per star.
template <typename S>
__attribute__((noinline)) std::uint64_t run_weighted_calls(const Table<S>& t, const S* x, const S* y, std::size_t n) {
  std::uint64_t acc = 0;
  for (std::size_t k = 0; k < n; ++k) {
    const starcal::flight::WeightedStar<S> r = starcal::flight::correct_star_weighted(t, x[k], y[k]);
    acc += r.star.status + (r.has_sigma ? 1u : 0u);
    asm volatile("" : : "r"(&r) : "memory");
  }
  return acc;
}

template <typename S>
int run(int mode, const std::vector<std::uint8_t>& bytes, std::size_t n) {
  auto store = std::make_unique<Store<S>>();
  const auto st = store->load_and_activate(bytes.data(), bytes.size());
  if (st != starcal::common::TableStatus::kOk) {
    std::fprintf(stderr, "table: %s\n", starcal::common::table_status_name(st));
    return 1;
  }
  const Table<S>& t = *store->active_unguarded();
  std::vector<S> x(n), y(n);
  std::uint64_t lcg = 0x2545F4914F6CDD1DULL;
  const double w = t.info.detector_width - 1.0, h = t.info.detector_height - 1.0;
  for (std::size_t k = 0; k < n; ++k) {
    lcg = lcg * 6364136223846793005ULL + 1442695040888963407ULL;
    const double u = static_cast<double>(lcg >> 11) * 0x1.0p-53;
    lcg = lcg * 6364136223846793005ULL + 1442695040888963407ULL;
    const double v = static_cast<double>(lcg >> 11) * 0x1.0p-53;
    x[k] = starcal::bench::to_scalar<S>(u * w);
    y[k] = starcal::bench::to_scalar<S>(v * h);
  }
  std::vector<Result<S>> out(1024);
  auto frame = std::make_unique<starcal::flight::StarFrame<S, 1024>>();
  starcal::flight::FrameOptics<S> optics;
  if (starcal::flight::optics_at(t, starcal::bench::to_scalar<S>(31.5), optics) != starcal::common::TableStatus::kOk) {
    std::fprintf(stderr, "optics_at failed\n");
    return 1;
  }
  const std::uint64_t acc = mode == 4   ? run_weighted_calls(t, x.data(), y.data(), n)
                            : mode == 3 ? run_thermal_calls(t, optics, x.data(), y.data(), n)
                            : mode == 2 ? run_frames(t, x.data(), y.data(), n, *frame)
                            : mode == 1 ? run_batches(t, x.data(), y.data(), n, out.data())
                                        : run_calls(t, x.data(), y.data(), n);
  std::printf("%llu\n", static_cast<unsigned long long>(acc));
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 5) {
    std::fprintf(stderr, "usage: %s call|batch|frame|thermal|weighted f64|f32|fixed TABLE.bin N\n", argv[0]);
    return 2;
  }
  const int mode = std::strcmp(argv[1], "weighted") == 0  ? 4
                   : std::strcmp(argv[1], "thermal") == 0 ? 3
                   : std::strcmp(argv[1], "frame") == 0 ? 2
                                                        : (std::strcmp(argv[1], "batch") == 0 ? 1 : 0);
  std::FILE* f = std::fopen(argv[3], "rb");
  if (f == nullptr) {
    std::fprintf(stderr, "cannot open %s\n", argv[3]);
    return 1;
  }
  std::vector<std::uint8_t> bytes;
  std::uint8_t buf[4096];
  std::size_t got;
  while ((got = std::fread(buf, 1, sizeof buf, f)) > 0) bytes.insert(bytes.end(), buf, buf + got);
  std::fclose(f);
  const std::size_t n = static_cast<std::size_t>(std::strtoull(argv[4], nullptr, 10));
  if (std::strcmp(argv[2], "f64") == 0) return run<double>(mode, bytes, n);
  if (std::strcmp(argv[2], "f32") == 0) return run<float>(mode, bytes, n);
  if (std::strcmp(argv[2], "fixed") == 0) return run<starcal::flight::FixedPx>(mode, bytes, n);
  std::fprintf(stderr, "unknown scalar %s\n", argv[2]);
  return 2;
}
