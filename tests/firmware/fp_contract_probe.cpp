// How far the runtime's answers move when the compiler may fuse a*b+c into
// one rounding (-ffp-contract=fast, GCC's default for -std=gnu++17) on a
// processor with fused multiply-add. Corrects 20000 pseudo-random centroids
// over the 1024 x 1024 px detector with the golden f64 and f32 tables and
// writes the star vectors' raw bytes (3 doubles + 3 floats per star, the
// target's byte order) to the file named by the last argument (on bare metal
// through semihosting). toolchains/fp-contract-probe.sh builds it per target
// with and without -ffp-contract=off and compares the files with the host's.
#include <cstdint>
#include <cstdio>

#include "starcal/flight/runtime.hpp"

#include "golden/golden_types.h"
#define starcal_golden_table_f64_IMPLEMENTATION
#include "golden/table_f64.h"
#define starcal_golden_table_f32_IMPLEMENTATION
#include "golden/table_f32.h"

namespace {
namespace fl = starcal::flight;
constexpr int kStars = 20000;
fl::TableStore<double, 16, 16> store_f64;
fl::TableStore<float, 16, 16> store_f32;

/// Uniform in [0, 1) from a 64-bit LCG (the same sequence on every target).
double next_unit(std::uint64_t& s) {
  s = s * 6364136223846793005ULL + 1442695040888963407ULL;
  return static_cast<double>(s >> 11) * (1.0 / 9007199254740992.0);
}
}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) return 2;
  std::FILE* out = std::fopen(argv[argc - 1], "wb");
  if (out == nullptr) return 3;
  if (store_f64.load_and_activate(starcal_golden_table_f64, starcal_golden_table_f64_LEN) !=
          starcal::common::TableStatus::kOk ||
      store_f32.load_and_activate(starcal_golden_table_f32, starcal_golden_table_f32_LEN) !=
          starcal::common::TableStatus::kOk) {
    return 4;
  }
  std::uint64_t s = 12345u;
  for (int k = 0; k < kStars; ++k) {
    const double x = next_unit(s) * 1024.0 - 0.5;
    const double y = next_unit(s) * 1024.0 - 0.5;
    const auto d = fl::correct_star(*store_f64.active_unguarded(), x, y);
    const auto f = fl::correct_star(*store_f32.active_unguarded(), static_cast<float>(x), static_cast<float>(y));
    const double dv[3] = {d.v.x, d.v.y, d.v.z};
    const float fv[3] = {f.v.x, f.v.y, f.v.z};
    if (std::fwrite(dv, sizeof dv, 1, out) != 1 || std::fwrite(fv, sizeof fv, 1, out) != 1) return 5;
  }
  return std::fclose(out) == 0 ? 0 : 6;
}
