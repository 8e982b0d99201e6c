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
#include "starcal/common/byte_order.hpp"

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

// The table is little-endian on every processor: common/'s readers and
// writers give the same values and bytes here as on x86-64. On a big-endian
// processor (qemu-ppc) a reader in host order would fail here, before the
// golden comparisons below.
TEST(GoldenBits, TableByteOrderIsLittleEndianOnThisProcessor) {
  namespace sc = starcal::common;
  const std::uint32_t one = 1u;
  unsigned char b0 = 0;
  std::memcpy(&b0, &one, 1);
  std::printf("  this processor is %s-endian\n", b0 == 1 ? "little" : "big");
  const std::uint8_t in[8] = {0x01, 0x23, 0x45, 0x67, 0x89, 0xAB, 0xCD, 0xEF};
  EXPECT_EQ(sc::get_u16(in), 0x2301u);
  EXPECT_EQ(sc::get_u32(in), 0x67452301u);
  EXPECT_EQ(sc::get_u64(in), 0xEFCDAB8967452301ull);
  EXPECT_EQ(sc::get_i32(in + 4), -271733879);  // 0xEFCDAB89
  const std::uint8_t f32_one_and_half[4] = {0x00, 0x00, 0xC0, 0x3F};
  EXPECT_EQ(sc::f32_from_bits(sc::get_u32(f32_one_and_half)), 1.5f);
  const std::uint8_t f64_minus_two_and_quarter[8] = {0, 0, 0, 0, 0, 0, 0x02, 0xC0};
  EXPECT_EQ(sc::get_f64(f64_minus_two_and_quarter), -2.25);
  std::uint8_t out[8] = {};
  sc::put_u16(out, 0x0A0Bu);
  EXPECT_EQ(std::memcmp(out, "\x0B\x0A", 2), 0);
  sc::put_u32(out, 0x0A0B0C0Du);
  EXPECT_EQ(std::memcmp(out, "\x0D\x0C\x0B\x0A", 4), 0);
  sc::put_f32(out, 1.5f);
  EXPECT_EQ(std::memcmp(out, f32_one_and_half, 4), 0);
  sc::put_f64(out, -2.25);
  EXPECT_EQ(std::memcmp(out, f64_minus_two_and_quarter, 8), 0);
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
