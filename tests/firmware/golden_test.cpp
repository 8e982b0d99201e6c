// Bare-metal test firmware (Cortex-M7, Cortex-M3): the flight runtime with
// tables embedded by `starcal export-c`, checked against golden vectors
// computed on the host (golden_checks.hpp). Prints through semihosting and
// returns the failure count (QEMU's exit status; CTest sees it).
// Which kinds run is chosen by the build: STARCAL_GOLDEN_F64/_F32/_FIXED,
// and STARCAL_GOLDEN_F32_LIMIT (0 = all stars) for the soft-float target.
#include "golden_checks.hpp"
#include "harness.hpp"

#ifndef STARCAL_GOLDEN_F32_LIMIT
#define STARCAL_GOLDEN_F32_LIMIT 0
#endif

int main() {
  starcal::fwtest::Harness h;
  std::printf("starcal firmware golden test: %d query centroids\n", static_cast<int>(starcal::golden::kStars));
#if STARCAL_GOLDEN_F64
  starcal::golden::check_f64(h);
#endif
#if STARCAL_GOLDEN_F32
  starcal::golden::check_f32(h, STARCAL_GOLDEN_F32_LIMIT);
#endif
#if STARCAL_GOLDEN_FIXED
  starcal::golden::check_fixed(h);
#endif
  return h.finish();
}
