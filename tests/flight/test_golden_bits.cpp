// Bit identity across processors: the golden tables written on
// x86-64 (tests/firmware/golden/, from `starcal fit` + `export-c`) load here
// and give the same float and fixed-point results, bit for bit, as the
// flight runtime gave on x86-64 (`starcal apply`); double agrees to 1e-12.
// This test runs natively, and under qemu-ppc (big-endian PowerPC) and
// qemu-aarch64 in the ppc-be / aarch64 presets. The checks themselves are
// shared with the bare-metal firmware: tests/firmware/golden_checks.hpp.
// Float bit identity needs -ffp-contract=off (no fused multiply-add): set on
// this target in tests/CMakeLists.txt and in every cross toolchain file.
#include <gtest/gtest.h>

#define STARCAL_GOLDEN_F64 1
#define STARCAL_GOLDEN_F32 1
#define STARCAL_GOLDEN_FIXED 1
#include "firmware/golden_checks.hpp"

namespace {

struct GtestReport {
  bool check(bool ok, const char* what, int index = -1) {
    EXPECT_TRUE(ok) << what << " [star " << index << "]";
    return ok;
  }
  bool check_near(double err, double tol, const char* what, int index = -1) {
    EXPECT_LE(err, tol) << what << " [star " << index << "]";
    return err <= tol;
  }
};

TEST(GoldenBits, ByteOrderOfThisProcessor) {
  const std::uint32_t one = 1u;
  unsigned char b0 = 0;
  std::memcpy(&b0, &one, 1);
  std::printf("  this processor is %s-endian\n", b0 == 1 ? "little" : "big");
  EXPECT_EQ(b0 == 1, __BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__);
}

TEST(GoldenBits, DoubleMatchesHost) {
  GtestReport r;
  starcal::golden::check_f64(r);
}

TEST(GoldenBits, FloatBitIdenticalToX86) {
  GtestReport r;
  starcal::golden::check_f32(r);
}

TEST(GoldenBits, FixedBitIdenticalToX86) {
  GtestReport r;
  starcal::golden::check_fixed(r);
}

}  // namespace
