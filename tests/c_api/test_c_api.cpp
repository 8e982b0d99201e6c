// The C interface (starcal/flight/starcal.h) from C++: every function, the
// table-management contract (load into the inactive slot, activate, verify,
// a refused load leaves the active table alone), and answers bit-identical
// to the C++ runtime on the golden tables. ctest names: c_api.CApi.*
#include <gtest/gtest.h>

#include <cstdint>
#include <cstdio>
#include <cstring>
#include <limits>
#include <memory>
#include <new>
#include <vector>

#include "starcal/common/table_blocks.hpp"
#include "starcal/common/table_header.hpp"
#include "starcal/common/table_sigma_encoder.hpp"
#include "starcal/flight/fixed_convert.hpp"
#include "starcal/flight/runtime.hpp"
#include "starcal/flight/starcal.h"

#include "golden/golden_types.h"
#include "golden/stars_f64.h"
#define starcal_golden_table_f64_IMPLEMENTATION
#include "golden/table_f64.h"
#define starcal_golden_table_f32_IMPLEMENTATION
#include "golden/table_f32.h"
#define starcal_golden_table_fixed_IMPLEMENTATION
#include "golden/table_fixed.h"
#define starcal_golden_table_scurve_f64_IMPLEMENTATION
#include "golden/table_scurve_f64.h"

namespace {

namespace fl = starcal::flight;
namespace sc = starcal::common;
constexpr std::size_t kStars = sizeof starcal_golden_stars_f64 / sizeof starcal_golden_stars_f64[0];
constexpr std::size_t kCap = STARCAL_C_CAPACITY;

std::uint32_t bits(float v) { return sc::f32_bits(v); }
std::uint64_t bits(double v) { return sc::f64_bits(v); }

// Stores are large (~200 KB): on the heap of the test, never on its stack.
template <typename T>
std::unique_ptr<T> make_store() {
  return std::make_unique<T>();
}

TEST(CApi, StatusNamesAreTheRuntimes) {
  // Every C++ status has a C value and the same name; the next one has none.
  ASSERT_EQ(STARCAL_TABLE_STATUS_COUNT, static_cast<int>(sc::kTableStatusCount));
  for (int v = 0; v < STARCAL_TABLE_STATUS_COUNT; ++v) {
    EXPECT_STREQ(starcal_table_status_name(static_cast<starcal_table_status>(v)),
                 sc::table_status_name(static_cast<sc::TableStatus>(v)));
    EXPECT_STRNE(starcal_table_status_name(static_cast<starcal_table_status>(v)), "unknown") << v;
  }
  EXPECT_STREQ(starcal_table_status_name(STARCAL_TABLE_BAD_CRC), "bad_crc");
  EXPECT_STREQ(starcal_table_status_name(STARCAL_TABLE_BAD_BLOCK), "bad_block");
  EXPECT_STREQ(starcal_table_status_name(STARCAL_TABLE_UNKNOWN_BLOCK), "unknown_block");
  EXPECT_STREQ(starcal_table_status_name(STARCAL_TABLE_BAD_ALIGNMENT), "bad_alignment");
  EXPECT_STREQ(starcal_table_status_name(static_cast<starcal_table_status>(STARCAL_TABLE_STATUS_COUNT)), "unknown");
  // (values outside the enumeration's range, e.g. 256 or -1, can only come from
  // C: c_api_golden.c checks them)
}

TEST(CApi, StarFlagNamesAreTheRuntimes) {
  ASSERT_EQ(STARCAL_STAR_FLAG_COUNT, static_cast<int>(sc::kStarStatusBitCount));
  EXPECT_STREQ(starcal_star_flag_name(STARCAL_STAR_OK), "ok");
  for (const auto& b : sc::kStarStatusBits) {
    EXPECT_STREQ(starcal_star_flag_name(static_cast<starcal_star_flag>(b.bit)), b.name);
  }
  EXPECT_STREQ(starcal_star_flag_name(STARCAL_STAR_REFERENCE_TEMPERATURE), "reference_temperature");
  EXPECT_STREQ(starcal_star_flag_name(static_cast<starcal_star_flag>(3)), "unknown");  // two flags
}

// A version-2 table (the golden S-curve table) with its block region
// replaced, re-sized and re-sealed with a valid CRC.
std::vector<std::uint8_t> scurve_table() {
  return std::vector<std::uint8_t>(starcal_golden_table_scurve_f64,
                                   starcal_golden_table_scurve_f64 + starcal_golden_table_scurve_f64_LEN);
}
std::size_t body_end(const std::vector<std::uint8_t>& b) {
  return sc::table_geometry(b[sc::hdr::kWidth], sc::get_u16(b.data() + sc::hdr::kNx), sc::get_u16(b.data() + sc::hdr::kNy))
      .body_end;
}
std::vector<std::uint8_t> with_blocks(const std::vector<std::uint8_t>& region) {
  std::vector<std::uint8_t> out = scurve_table();
  out.resize(body_end(out));
  out.insert(out.end(), region.begin(), region.end());
  out.resize(out.size() + 4u);
  sc::put_u32(out.data() + sc::hdr::kTotalSize, static_cast<std::uint32_t>(out.size()));
  sc::put_u32(out.data() + out.size() - 4u, sc::crc32(out.data(), out.size() - 4u));
  return out;
}
std::vector<std::uint8_t> scurve_region() {
  std::vector<std::uint8_t> b = scurve_table();
  const std::size_t from = body_end(b);
  b.resize(b.size() - 4u);
  b.erase(b.begin(), b.begin() + static_cast<std::ptrdiff_t>(from));
  return b;
}

TEST(CApi, BlockStatusesOfAVersion2TableHaveTheirCNames) {
  auto s = make_store<starcal_store_f64>();
  ASSERT_EQ(starcal_f64_init(s.get(), sizeof *s), STARCAL_TABLE_OK);
  ASSERT_EQ(starcal_f64_load(s.get(), starcal_golden_table_scurve_f64, starcal_golden_table_scurve_f64_size),
            STARCAL_TABLE_OK);
  std::vector<std::uint8_t> region = scurve_region();
  std::vector<std::uint8_t> twice = region;
  twice.insert(twice.end(), region.begin(), region.end());  // the S-curve block twice
  starcal_table_status st = starcal_f64_load(s.get(), with_blocks(twice).data(), with_blocks(twice).size());
  EXPECT_EQ(st, STARCAL_TABLE_BAD_BLOCK);
  EXPECT_STREQ(starcal_table_status_name(st), "bad_block");
  std::vector<std::uint8_t> must = region;
  const std::uint8_t unknown[12] = {0x01, 0x70, static_cast<std::uint8_t>(sc::kBlockMustUnderstand & 0xFFu),
                                    static_cast<std::uint8_t>(sc::kBlockMustUnderstand >> 8), 4, 0, 0, 0, 1, 2, 3, 4};
  must.insert(must.end(), unknown, unknown + sizeof unknown);
  st = starcal_f64_load(s.get(), with_blocks(must).data(), with_blocks(must).size());
  EXPECT_EQ(st, STARCAL_TABLE_UNKNOWN_BLOCK);
  EXPECT_STREQ(starcal_table_status_name(st), "unknown_block");
}

TEST(CApi, StoreSizesAreTheRuntimes) {
  EXPECT_EQ(sizeof(starcal_store_f64), sizeof(fl::TableStore<double, kCap, kCap>));
  EXPECT_EQ(sizeof(starcal_store_f32), sizeof(fl::TableStore<float, kCap, kCap>));
  EXPECT_EQ(sizeof(starcal_store_fixed), sizeof(fl::TableStore<fl::FixedPx, kCap, kCap>));
}

TEST(CApi, InitRefusesAStoreOfAnotherSizeAndNull) {
  auto s = make_store<starcal_store_f32>();
  EXPECT_EQ(starcal_f32_init(s.get(), sizeof *s - 8), STARCAL_TABLE_SIZE_MISMATCH);
  EXPECT_EQ(starcal_f32_init(s.get(), sizeof *s + 8), STARCAL_TABLE_SIZE_MISMATCH);
  EXPECT_EQ(starcal_f32_init(nullptr, sizeof *s), STARCAL_TABLE_NO_ACTIVE_TABLE);
  EXPECT_EQ(starcal_f32_load(nullptr, starcal_golden_table_f32, starcal_golden_table_f32_size),
            STARCAL_TABLE_NO_ACTIVE_TABLE);
  EXPECT_EQ(starcal_f32_activate(nullptr), STARCAL_TABLE_NO_ACTIVE_TABLE);
  EXPECT_EQ(starcal_f32_verify(nullptr), STARCAL_TABLE_NO_ACTIVE_TABLE);
  starcal_star_f32 out{};
  EXPECT_EQ(starcal_f32_correct(nullptr, 1.0f, 2.0f, &out), STARCAL_STAR_NO_TABLE);
  float x = 1.0f;
  EXPECT_EQ(starcal_f32_correct_many(s.get(), nullptr, &x, 1, &out), 0u);
  EXPECT_EQ(starcal_f32_correct_many(s.get(), &x, &x, 1, nullptr), 0u);
}

TEST(CApi, NothingToCorrectWithBeforeActivation) {
  auto s = make_store<starcal_store_f32>();
  std::memset(s.get(), 0xA5, sizeof *s);  // init must not depend on zeroed storage
  ASSERT_EQ(starcal_f32_init(s.get(), sizeof *s), STARCAL_TABLE_OK);
  starcal_star_f32 out{};
  EXPECT_EQ(starcal_f32_correct(s.get(), 100.5f, 200.25f, &out), STARCAL_STAR_NO_TABLE);
  EXPECT_EQ(out.status, STARCAL_STAR_NO_TABLE);
  EXPECT_EQ(out.x_px, 100.5f);
  EXPECT_EQ(out.vx, 0.0f);
  EXPECT_EQ(out.vz, 0.0f);
  EXPECT_EQ(starcal_f32_verify(s.get()), STARCAL_TABLE_NO_ACTIVE_TABLE);
  EXPECT_EQ(starcal_f32_activate(s.get()), STARCAL_TABLE_NOTHING_TO_ACTIVATE);
  // loaded is not active yet
  ASSERT_EQ(starcal_f32_load(s.get(), starcal_golden_table_f32, starcal_golden_table_f32_size), STARCAL_TABLE_OK);
  EXPECT_EQ(starcal_f32_correct(s.get(), 100.5f, 200.25f, &out), STARCAL_STAR_NO_TABLE);
  ASSERT_EQ(starcal_f32_activate(s.get()), STARCAL_TABLE_OK);
  EXPECT_EQ(starcal_f32_correct(s.get(), 100.5f, 200.25f, &out) & STARCAL_STAR_NO_TABLE, 0);
  EXPECT_GT(out.vz, 0.9f);
  EXPECT_EQ(starcal_f32_activate(s.get()), STARCAL_TABLE_NOTHING_TO_ACTIVATE);  // once per load
}

TEST(CApi, ARefusedLoadLeavesTheActiveTableInUse) {
  auto s = make_store<starcal_store_f64>();
  ASSERT_EQ(starcal_f64_init(s.get(), sizeof *s), STARCAL_TABLE_OK);
  ASSERT_EQ(starcal_f64_load(s.get(), starcal_golden_table_f64, starcal_golden_table_f64_size), STARCAL_TABLE_OK);
  ASSERT_EQ(starcal_f64_activate(s.get()), STARCAL_TABLE_OK);
  starcal_star_f64 before{}, after{};
  starcal_f64_correct(s.get(), 300.0, 400.0, &before);
  std::vector<std::uint8_t> bad(starcal_golden_table_f64, starcal_golden_table_f64 + starcal_golden_table_f64_size);
  bad[100] ^= 0x40u;
  EXPECT_EQ(starcal_f64_load(s.get(), bad.data(), bad.size()), STARCAL_TABLE_BAD_CRC);
  EXPECT_EQ(starcal_f64_load(s.get(), bad.data(), 10), STARCAL_TABLE_TOO_SHORT);
  EXPECT_EQ(starcal_f64_load(s.get(), nullptr, 0), STARCAL_TABLE_TOO_SHORT);
  EXPECT_EQ(starcal_f64_activate(s.get()), STARCAL_TABLE_NOTHING_TO_ACTIVATE);
  starcal_f64_correct(s.get(), 300.0, 400.0, &after);
  EXPECT_EQ(bits(after.vx), bits(before.vx));
  EXPECT_EQ(bits(after.vy), bits(before.vy));
  EXPECT_EQ(bits(after.vz), bits(before.vz));
  EXPECT_EQ(starcal_f64_verify(s.get()), STARCAL_TABLE_OK);
}

TEST(CApi, VerifyCatchesAnUpsetInTheDecodedTable) {
  auto s = make_store<starcal_store_fixed>();
  ASSERT_EQ(starcal_fixed_init(s.get(), sizeof *s), STARCAL_TABLE_OK);
  ASSERT_EQ(starcal_fixed_load(s.get(), starcal_golden_table_fixed, starcal_golden_table_fixed_size), STARCAL_TABLE_OK);
  ASSERT_EQ(starcal_fixed_activate(s.get()), STARCAL_TABLE_OK);
  EXPECT_EQ(starcal_fixed_verify(s.get()), STARCAL_TABLE_OK);
  // the store the C interface built in these bytes, as the C++ runtime sees it
  auto* store = std::launder(reinterpret_cast<fl::TableStore<fl::FixedPx, kCap, kCap>*>(s->bytes));
  fl::TableStoreFaultInjection::active_table(*store)->rx[3] ^= 0x100;
  EXPECT_EQ(starcal_fixed_verify(s.get()), STARCAL_TABLE_BAD_CRC);
}

// Every golden centroid: the C interface gives the C++ runtime's answer, bit
// for bit, star by star and as a batch.
template <typename S, typename CStore, typename CStar, typename Init, typename Load, typename Act, typename One,
          typename Many, typename In, typename Cmp>
void expect_same_as_runtime(const std::uint8_t* table, std::size_t len, Init init, Load load, Act act, One one,
                            Many many, In in, Cmp same) {
  auto s = make_store<CStore>();
  ASSERT_EQ(init(s.get(), sizeof *s), STARCAL_TABLE_OK);
  ASSERT_EQ(load(s.get(), table, len), STARCAL_TABLE_OK);
  ASSERT_EQ(act(s.get()), STARCAL_TABLE_OK);
  auto ref = std::make_unique<fl::TableStore<S, kCap, kCap>>();
  ASSERT_EQ(ref->load_and_activate(table, len), sc::TableStatus::kOk);
  const auto& t = *ref->active_unguarded();
  std::vector<decltype(in(0.0))> xs, ys;
  for (std::size_t k = 0; k < kStars; ++k) {
    xs.push_back(in(starcal_golden_stars_f64[k].x_px));
    ys.push_back(in(starcal_golden_stars_f64[k].y_px));
  }
  std::vector<CStar> batch(kStars);
  ASSERT_EQ(many(s.get(), xs.data(), ys.data(), kStars, batch.data()), kStars);
  for (std::size_t k = 0; k < kStars; ++k) {
    CStar c{};
    const std::uint8_t st = one(s.get(), xs[k], ys[k], &c);
    const auto r = fl::correct_star(t, xs[k], ys[k]);
    EXPECT_EQ(st, r.status) << k;
    EXPECT_TRUE(same(c, r)) << k;
    EXPECT_TRUE(same(batch[k], r)) << k;
  }
}

TEST(CApi, F64AnswersAreTheRuntimes) {
  expect_same_as_runtime<double, starcal_store_f64, starcal_star_f64>(
      starcal_golden_table_f64, starcal_golden_table_f64_size, starcal_f64_init, starcal_f64_load,
      starcal_f64_activate, starcal_f64_correct, starcal_f64_correct_many, [](double v) { return v; },
      [](const starcal_star_f64& c, const fl::CorrectedStar<double, double>& r) {
        return bits(c.x_px) == bits(r.x_px) && bits(c.y_px) == bits(r.y_px) && bits(c.vx) == bits(r.v.x) &&
               bits(c.vy) == bits(r.v.y) && bits(c.vz) == bits(r.v.z) && c.status == r.status;
      });
}

TEST(CApi, F32AnswersAreTheRuntimes) {
  expect_same_as_runtime<float, starcal_store_f32, starcal_star_f32>(
      starcal_golden_table_f32, starcal_golden_table_f32_size, starcal_f32_init, starcal_f32_load,
      starcal_f32_activate, starcal_f32_correct, starcal_f32_correct_many,
      [](double v) { return static_cast<float>(v); },
      [](const starcal_star_f32& c, const fl::CorrectedStar<float, float>& r) {
        return bits(c.x_px) == bits(r.x_px) && bits(c.y_px) == bits(r.y_px) && bits(c.vx) == bits(r.v.x) &&
               bits(c.vy) == bits(r.v.y) && bits(c.vz) == bits(r.v.z) && c.status == r.status;
      });
}

TEST(CApi, FixedAnswersAreTheRuntimes) {
  auto one = [](const starcal_store_fixed* s, fl::FixedPx x, fl::FixedPx y, starcal_star_fixed* o) {
    return starcal_fixed_correct(s, x.raw(), y.raw(), o);
  };
  auto many = [](const starcal_store_fixed* s, const fl::FixedPx* x, const fl::FixedPx* y, std::size_t n,
                 starcal_star_fixed* o) {
    std::vector<std::int32_t> xr(n), yr(n);
    for (std::size_t k = 0; k < n; ++k) {
      xr[k] = x[k].raw();
      yr[k] = y[k].raw();
    }
    return starcal_fixed_correct_many(s, xr.data(), yr.data(), n, o);
  };
  expect_same_as_runtime<fl::FixedPx, starcal_store_fixed, starcal_star_fixed>(
      starcal_golden_table_fixed, starcal_golden_table_fixed_size, starcal_fixed_init, starcal_fixed_load,
      starcal_fixed_activate, one, many, [](double v) { return fl::fixed_from_double<16>(v); },
      [](const starcal_star_fixed& c, const fl::CorrectedStar<fl::FixedPx, fl::FixedUnit>& r) {
        return c.x_q16 == r.x_px.raw() && c.y_q16 == r.y_px.raw() && c.vx_q30 == r.v.x.raw() &&
               c.vy_q30 == r.v.y.raw() && c.vz_q30 == r.v.z.raw() && c.status == r.status;
      });
}

TEST(CApi, CorrectManyProcessesAtMostTheBatchLimit) {
  auto s = make_store<starcal_store_f32>();
  ASSERT_EQ(starcal_f32_init(s.get(), sizeof *s), STARCAL_TABLE_OK);
  ASSERT_EQ(starcal_f32_load(s.get(), starcal_golden_table_f32, starcal_golden_table_f32_size), STARCAL_TABLE_OK);
  ASSERT_EQ(starcal_f32_activate(s.get()), STARCAL_TABLE_OK);
  const std::size_t n = STARCAL_MAX_BATCH_STARS + 10u;
  std::vector<float> x(n, 512.0f), y(n, 256.0f);
  std::vector<starcal_star_f32> out(n);
  out[STARCAL_MAX_BATCH_STARS].status = 0xEE;  // must stay untouched
  EXPECT_EQ(starcal_f32_correct_many(s.get(), x.data(), y.data(), n, out.data()), STARCAL_MAX_BATCH_STARS);
  EXPECT_EQ(out[STARCAL_MAX_BATCH_STARS].status, 0xEE);
  EXPECT_EQ(out[STARCAL_MAX_BATCH_STARS - 1].status, STARCAL_STAR_OK);
  x[7] = std::numeric_limits<float>::quiet_NaN();
  EXPECT_EQ(starcal_f32_correct_many(s.get(), x.data(), y.data(), 8, out.data()), 8u);
  EXPECT_EQ(out[7].status, STARCAL_STAR_NON_FINITE);
  EXPECT_EQ(out[7].vz, 0.0f);
}

TEST(CApi, InitRefusesMisalignedStorage) {
  // Storage from a byte pool: 8 more bytes than a store, the store placed 4
  // bytes in (aligned for 4, not for the store's 8).
  std::vector<std::uint64_t> pool(sizeof(starcal_store_f64) / 8u + 2u);
  auto* bytes = reinterpret_cast<unsigned char*>(pool.data());
  for (std::size_t off : {1u, 2u, 4u}) {
    auto* s = reinterpret_cast<starcal_store_f64*>(bytes + off);
    EXPECT_EQ(starcal_f64_init(s, sizeof(starcal_store_f64)), STARCAL_TABLE_BAD_ALIGNMENT) << off;
  }
  auto* aligned = reinterpret_cast<starcal_store_f64*>(bytes);
  ASSERT_EQ(starcal_f64_init(aligned, sizeof *aligned), STARCAL_TABLE_OK);
  ASSERT_EQ(starcal_f64_load_and_activate(aligned, starcal_golden_table_f64, starcal_golden_table_f64_size),
            STARCAL_TABLE_OK);
  // Optics in misaligned storage are refused too, and not written.
  std::vector<std::uint64_t> opool(sizeof(starcal_optics_f64) / 8u + 2u, 0u);
  auto* o = reinterpret_cast<starcal_optics_f64*>(reinterpret_cast<unsigned char*>(opool.data()) + 4);
  EXPECT_EQ(starcal_f64_optics_at(aligned, 20.0, o), STARCAL_TABLE_BAD_ALIGNMENT);
  for (std::uint64_t w : opool) EXPECT_EQ(w, 0u);
}

TEST(CApi, CorrectManyWithANullStoreProcessesNothing) {
  float x[3] = {100.0f, 200.0f, 300.0f}, y[3] = {50.0f, 60.0f, 70.0f};
  starcal_star_f32 out[3];
  std::memset(out, 0x5A, sizeof out);
  EXPECT_EQ(starcal_f32_correct_many(nullptr, x, y, 3, out), 0u);
  EXPECT_EQ(out[0].status, 0x5A);  // nothing written
  // A store without an active table processes the batch: every star no_table.
  auto s = make_store<starcal_store_f32>();
  ASSERT_EQ(starcal_f32_init(s.get(), sizeof *s), STARCAL_TABLE_OK);
  EXPECT_EQ(starcal_f32_correct_many(s.get(), x, y, 3, out), 3u);
  for (const auto& o : out) {
    EXPECT_EQ(o.status, STARCAL_STAR_NO_TABLE);
    EXPECT_EQ(o.vz, 0.0f);
  }
}

TEST(CApi, LoadAndActivateSwitchesOrLeavesTheActiveTable) {
  auto s = make_store<starcal_store_fixed>();
  ASSERT_EQ(starcal_fixed_init(s.get(), sizeof *s), STARCAL_TABLE_OK);
  EXPECT_EQ(starcal_fixed_load_and_activate(nullptr, starcal_golden_table_fixed, starcal_golden_table_fixed_size),
            STARCAL_TABLE_NO_ACTIVE_TABLE);
  ASSERT_EQ(starcal_fixed_load_and_activate(s.get(), starcal_golden_table_fixed, starcal_golden_table_fixed_size),
            STARCAL_TABLE_OK);
  starcal_table_info info{};
  ASSERT_EQ(starcal_fixed_table_info(s.get(), &info), STARCAL_TABLE_OK);
  EXPECT_EQ(info.activations, 1u);
  std::vector<std::uint8_t> bad(starcal_golden_table_fixed, starcal_golden_table_fixed + starcal_golden_table_fixed_size);
  bad[64] ^= 1u;
  EXPECT_EQ(starcal_fixed_load_and_activate(s.get(), bad.data(), bad.size()), STARCAL_TABLE_BAD_CRC);
  ASSERT_EQ(starcal_fixed_table_info(s.get(), &info), STARCAL_TABLE_OK);
  EXPECT_EQ(info.activations, 1u);  // the refused load activated nothing
  EXPECT_EQ(info.slot, 0u);
  starcal_star_fixed star{};
  EXPECT_EQ(starcal_fixed_correct(s.get(), 300 * 65536, 400 * 65536, &star) & STARCAL_STAR_NO_TABLE, 0);
  ASSERT_EQ(starcal_fixed_load_and_activate(s.get(), starcal_golden_table_fixed, starcal_golden_table_fixed_size),
            STARCAL_TABLE_OK);
  ASSERT_EQ(starcal_fixed_table_info(s.get(), &info), STARCAL_TABLE_OK);
  EXPECT_EQ(info.activations, 2u);
  EXPECT_EQ(info.slot, 1u);
}

TEST(CApi, TableInfoIdentifiesTheActiveTable) {
  auto s = make_store<starcal_store_f32>();
  ASSERT_EQ(starcal_f32_init(s.get(), sizeof *s), STARCAL_TABLE_OK);
  starcal_table_info info;
  std::memset(&info, 0x33, sizeof info);
  const starcal_table_info untouched = info;
  EXPECT_EQ(starcal_f32_table_info(s.get(), &info), STARCAL_TABLE_NO_ACTIVE_TABLE);
  EXPECT_EQ(starcal_f32_table_info(nullptr, &info), STARCAL_TABLE_NO_ACTIVE_TABLE);
  EXPECT_EQ(std::memcmp(&info, &untouched, sizeof info), 0);
  ASSERT_EQ(starcal_f32_load_and_activate(s.get(), starcal_golden_table_f32, starcal_golden_table_f32_size),
            STARCAL_TABLE_OK);
  EXPECT_EQ(starcal_f32_table_info(s.get(), nullptr), STARCAL_TABLE_NO_ACTIVE_TABLE);
  ASSERT_EQ(starcal_f32_table_info(s.get(), &info), STARCAL_TABLE_OK);
  // Against the packed bytes themselves (the header parser of common/).
  sc::TableHeader h;
  ASSERT_EQ(sc::parse_table_header(starcal_golden_table_f32, starcal_golden_table_f32_size, h), sc::TableStatus::kOk);
  EXPECT_EQ(info.crc32, h.stored_crc);
  EXPECT_EQ(info.crc32, static_cast<std::uint32_t>(starcal_golden_table_f32_CRC32));
  EXPECT_EQ(info.total_bytes, starcal_golden_table_f32_size);
  EXPECT_EQ(info.format_version, h.version);
  EXPECT_EQ(info.nx, h.nx);
  EXPECT_EQ(info.ny, h.ny);
  EXPECT_EQ(info.detector_width, h.detector_width);
  EXPECT_EQ(info.scalar_kind, static_cast<std::uint8_t>(sc::ScalarKind::kF32));
  EXPECT_EQ(info.scurve_bins, 0u);
  EXPECT_EQ(info.thermal_order, 0u);
  EXPECT_EQ(info.thermal_lo_q16, 0);
  EXPECT_EQ(info.slot, 0u);
  EXPECT_EQ(info.activations, 1u);
  EXPECT_EQ(info.exact_lookup, 0u);  // the golden mesh is well-conditioned
  EXPECT_EQ(info.scurve_phase_slope_q8, 0u);
  // A version-2 table with an S-curve block.
  auto d = make_store<starcal_store_f64>();
  ASSERT_EQ(starcal_f64_init(d.get(), sizeof *d), STARCAL_TABLE_OK);
  ASSERT_EQ(starcal_f64_load_and_activate(d.get(), starcal_golden_table_scurve_f64, starcal_golden_table_scurve_f64_size),
            STARCAL_TABLE_OK);
  ASSERT_EQ(starcal_f64_table_info(d.get(), &info), STARCAL_TABLE_OK);
  EXPECT_EQ(info.format_version, 2u);
  EXPECT_GT(info.scurve_bins, 0u);
  EXPECT_EQ(info.scalar_kind, static_cast<std::uint8_t>(sc::ScalarKind::kF64));
  // The golden S-curve's phase slope, as the runtime decided it at load.
  EXPECT_GT(info.scurve_phase_slope_q8, 0u);
  EXPECT_LE(info.scurve_phase_slope_q8, 16u * 256u);
}

TEST(CApi, VersionMacrosAreOneVersion) {
  char s[32];
  std::snprintf(s, sizeof s, "%d.%d.%d", STARCAL_VERSION_MAJOR, STARCAL_VERSION_MINOR, STARCAL_VERSION_PATCH);
  EXPECT_STREQ(s, STARCAL_VERSION_STRING);
  EXPECT_EQ(STARCAL_VERSION_NUMBER, STARCAL_VERSION_MAJOR * 10000 + STARCAL_VERSION_MINOR * 100 + STARCAL_VERSION_PATCH);
}

}  // namespace

// ---- per-frame temperature -------------------------------------------------

#include "support/synthetic_table.hpp"

namespace {

template <typename S, typename CStore, typename CFrame, typename CStar, typename Init, typename Load, typename Act,
          typename MakeFrame, typename InFrame, typename ManyInFrame, typename Correct>
void check_optics(sc::ScalarKind kind, Init init, Load load, Act activate, MakeFrame make_frame, InFrame in_frame,
                  ManyInFrame many_in_frame, Correct correct, S t_in, S t_out, S t_nan, bool has_nan) {
  namespace st = starcal::testing;
  const auto bytes = st::pack(st::default_thermal_model(), kind);
  ASSERT_FALSE(bytes.empty());
  auto store = make_store<CStore>();
  ASSERT_EQ(init(store.get(), sizeof *store), STARCAL_TABLE_OK);
  CFrame frame{};
  EXPECT_EQ(make_frame(store.get(), t_in, &frame), STARCAL_TABLE_NO_ACTIVE_TABLE);  // nothing active yet
  ASSERT_EQ(load(store.get(), bytes.data(), bytes.size()), STARCAL_TABLE_OK);
  ASSERT_EQ(activate(store.get()), STARCAL_TABLE_OK);
  ASSERT_EQ(make_frame(store.get(), t_in, &frame), STARCAL_TABLE_OK);
  // The C++ runtime on the same bytes and temperature.
  static fl::CoefficientTable<S, kCap, kCap> t;
  ASSERT_EQ(fl::decode_table(bytes.data(), bytes.size(), t), sc::TableStatus::kOk);
  fl::FrameOptics<S> o;
  ASSERT_EQ(fl::optics_at(t, t_in, o), sc::TableStatus::kOk);
  using In = std::conditional_t<std::is_same<S, fl::FixedPx>::value, std::int32_t, S>;
  constexpr int kN = 64;
  In xin[kN], yin[kN];
  CStar many[kN + 1];
  many[kN].status = 0xEE;  // beyond the count: untouched
  for (int k = 0; k < kN; ++k) {
    const double x = 7.1 + 15.9 * k, y = 1010.3 - 14.7 * k;
    if constexpr (std::is_same<S, fl::FixedPx>::value) {
      xin[k] = fl::fixed_from_double<16>(x).raw();
      yin[k] = fl::fixed_from_double<16>(y).raw();
    } else {
      xin[k] = static_cast<S>(x);
      yin[k] = static_cast<S>(y);
    }
  }
  ASSERT_EQ(many_in_frame(store.get(), &frame, xin, yin, kN, many), static_cast<std::size_t>(kN));
  EXPECT_EQ(many[kN].status, 0xEE);
  EXPECT_EQ(many_in_frame(nullptr, &frame, xin, yin, kN, many), 0u);  // NULL store: nothing processed
  for (int k = 0; k < kN; ++k) {
    S xs{}, ys{};
    if constexpr (std::is_same<S, fl::FixedPx>::value) {
      xs = fl::FixedPx::from_raw(xin[k]);
      ys = fl::FixedPx::from_raw(yin[k]);
    } else {
      xs = xin[k];
      ys = yin[k];
    }
    // In the frame, and without one (the table's own optics).
    const auto want = fl::correct_star(t, o, xs, ys);
    const auto want_plain = fl::correct_star(t, xs, ys);  // the table's own optics: the reference temperature
    CStar got{}, plain{};
    in_frame(store.get(), &frame, xin[k], yin[k], &got);
    EXPECT_EQ(correct(store.get(), xin[k], yin[k], &plain), want_plain.status);
    EXPECT_NE(plain.status & STARCAL_STAR_REFERENCE_TEMPERATURE, 0) << k;
    EXPECT_EQ(got.status & STARCAL_STAR_REFERENCE_TEMPERATURE, 0) << k;
    if constexpr (std::is_same<S, fl::FixedPx>::value) {
      for (const auto& [c, r] : {std::pair{got, want}, std::pair{plain, want_plain}, std::pair{many[k], want}}) {
        EXPECT_EQ(c.vx_q30, r.v.x.raw()) << k;
        EXPECT_EQ(c.vy_q30, r.v.y.raw()) << k;
        EXPECT_EQ(c.vz_q30, r.v.z.raw()) << k;
        EXPECT_EQ(c.x_q16, r.x_px.raw()) << k;
        EXPECT_EQ(c.y_q16, r.y_px.raw()) << k;
      }
    } else {
      for (const auto& [c, r] : {std::pair{got, want}, std::pair{plain, want_plain}, std::pair{many[k], want}}) {
        EXPECT_EQ(bits(c.vx), bits(r.v.x)) << k;
        EXPECT_EQ(bits(c.vy), bits(r.v.y)) << k;
        EXPECT_EQ(bits(c.vz), bits(r.v.z)) << k;
        EXPECT_EQ(bits(c.x_px), bits(r.x_px)) << k;
        EXPECT_EQ(bits(c.y_px), bits(r.y_px)) << k;
      }
    }
    EXPECT_EQ(got.status, want.status) << k;
    EXPECT_EQ(many[k].status, want.status) << k;
    EXPECT_EQ(plain.status, want_plain.status) << k;
  }
  // Outside the range: the bit on every star.
  ASSERT_EQ(make_frame(store.get(), t_out, &frame), STARCAL_TABLE_OK);
  CStar s{};
  if constexpr (std::is_same<S, fl::FixedPx>::value) {
    EXPECT_NE(in_frame(store.get(), &frame, 300 * 65536, 400 * 65536, &s) & STARCAL_STAR_TEMPERATURE_OUTSIDE_CALIBRATION, 0);
  } else {
    EXPECT_NE(in_frame(store.get(), &frame, S(300), S(400), &s) & STARCAL_STAR_TEMPERATURE_OUTSIDE_CALIBRATION, 0);
  }
  // Non-finite: refused, the frame as it was.
  if (has_nan) {
    const CFrame before = frame;
    EXPECT_EQ(make_frame(store.get(), t_nan, &frame), STARCAL_TABLE_NON_FINITE);
    EXPECT_EQ(std::memcmp(&before, &frame, sizeof frame), 0);
  }
  // After another table is activated the old frame no longer applies.
  const auto other = st::pack(st::default_thermal_model(5u), kind);
  ASSERT_EQ(load(store.get(), other.data(), other.size()), STARCAL_TABLE_OK);
  ASSERT_EQ(activate(store.get()), STARCAL_TABLE_OK);
  if constexpr (std::is_same<S, fl::FixedPx>::value) {
    EXPECT_EQ(in_frame(store.get(), &frame, 300 * 65536, 400 * 65536, &s), STARCAL_STAR_NO_TABLE);
  } else {
    EXPECT_EQ(in_frame(store.get(), &frame, S(300), S(400), &s), STARCAL_STAR_NO_TABLE);
  }
}

}  // namespace

TEST(CApi, FramesCarryTheTemperatureOfTheActiveTable) {
  check_optics<double, starcal_store_f64, starcal_optics_f64, starcal_star_f64>(
      sc::ScalarKind::kF64, starcal_f64_init, starcal_f64_load, starcal_f64_activate, starcal_f64_optics_at,
      starcal_f64_correct_in_frame, starcal_f64_correct_many_in_frame, starcal_f64_correct, 33.5, 80.0, std::numeric_limits<double>::quiet_NaN(), true);
  check_optics<float, starcal_store_f32, starcal_optics_f32, starcal_star_f32>(
      sc::ScalarKind::kF32, starcal_f32_init, starcal_f32_load, starcal_f32_activate, starcal_f32_optics_at,
      starcal_f32_correct_in_frame, starcal_f32_correct_many_in_frame, starcal_f32_correct, 33.5f, -40.0f, std::numeric_limits<float>::infinity(), true);
  check_optics<fl::FixedPx, starcal_store_fixed, starcal_optics_fixed, starcal_star_fixed>(
      sc::ScalarKind::kFixed, starcal_fixed_init, starcal_fixed_load, starcal_fixed_activate,
      [](const starcal_store_fixed* s, fl::FixedPx t, starcal_optics_fixed* f) { return starcal_fixed_optics_at(s, t.raw(), f); },
      starcal_fixed_correct_in_frame, starcal_fixed_correct_many_in_frame, starcal_fixed_correct,
      fl::fixed_from_double<16>(33.5),
      fl::fixed_from_double<16>(70.0), fl::FixedPx{}, false);
}

TEST(CApi, TableInfoReportsTheTemperatureModel) {
  namespace st = starcal::testing;
  const st::SyntheticModel m = st::default_thermal_model();
  for (sc::ScalarKind kind : {sc::ScalarKind::kF64, sc::ScalarKind::kFixed}) {
    const auto bytes = st::pack(m, kind);
    ASSERT_FALSE(bytes.empty());
    starcal_table_info info{};
    if (kind == sc::ScalarKind::kF64) {
      auto s = make_store<starcal_store_f64>();
      ASSERT_EQ(starcal_f64_init(s.get(), sizeof *s), STARCAL_TABLE_OK);
      ASSERT_EQ(starcal_f64_load_and_activate(s.get(), bytes.data(), bytes.size()), STARCAL_TABLE_OK);
      ASSERT_EQ(starcal_f64_table_info(s.get(), &info), STARCAL_TABLE_OK);
    } else {
      auto s = make_store<starcal_store_fixed>();
      ASSERT_EQ(starcal_fixed_init(s.get(), sizeof *s), STARCAL_TABLE_OK);
      ASSERT_EQ(starcal_fixed_load_and_activate(s.get(), bytes.data(), bytes.size()), STARCAL_TABLE_OK);
      ASSERT_EQ(starcal_fixed_table_info(s.get(), &info), STARCAL_TABLE_OK);
    }
    EXPECT_EQ(info.thermal_order, m.thermal.order);
    // The calibrated range and reference of the model, in Q16 °C (what the table stores).
    EXPECT_EQ(info.thermal_lo_q16, fl::fixed_from_double<16>(m.thermal.lo_c).raw());
    EXPECT_EQ(info.thermal_hi_q16, fl::fixed_from_double<16>(m.thermal.hi_c).raw());
    EXPECT_EQ(info.thermal_reference_q16, fl::fixed_from_double<16>(m.thermal.reference_c).raw());
    EXPECT_EQ(info.format_version, 2u);
    EXPECT_EQ(info.nx, 10u);
  }
}


namespace {

/// The golden f64 table with a star-weight block (σ = 1 + cell/8 arcsec in x, 2 + cell/16 in y).
std::vector<std::uint8_t> golden_with_sigma(std::size_t& cells) {
  std::vector<std::uint8_t> t(starcal_golden_table_f64, starcal_golden_table_f64 + starcal_golden_table_f64_size);
  cells = static_cast<std::size_t>(sc::get_u16(t.data() + sc::hdr::kNx) - 1) *
          static_cast<std::size_t>(sc::get_u16(t.data() + sc::hdr::kNy) - 1);
  std::vector<double> sx(cells), sy(cells);
  for (std::size_t c = 0; c < cells; ++c) {
    sx[c] = 1.0 + static_cast<double>(c) / 8.0;
    sy[c] = 2.0 + static_cast<double>(c) / 16.0;
  }
  std::size_t size = t.size();
  t.resize(size + sc::sigma_block_size(cells));
  EXPECT_EQ(sc::append_sigma_block(t.data(), size, t.size(), sx.data(), sy.data()), sc::EncodeError::kNone);
  t.resize(size);
  return t;
}

}  // namespace

TEST(CApi, CorrectWeightedIsCorrectAndTheRuntimesSigma) {
  std::size_t cells = 0;
  const std::vector<std::uint8_t> t = golden_with_sigma(cells);
  auto s64 = make_store<starcal_store_f64>();
  auto s32 = make_store<starcal_store_f32>();
  auto sq = make_store<starcal_store_fixed>();
  ASSERT_EQ(starcal_f64_init(s64.get(), sizeof *s64), STARCAL_TABLE_OK);
  ASSERT_EQ(starcal_f32_init(s32.get(), sizeof *s32), STARCAL_TABLE_OK);
  ASSERT_EQ(starcal_fixed_init(sq.get(), sizeof *sq), STARCAL_TABLE_OK);
  // No table yet: no σ, and the flag says so.
  starcal_star_f64 a{};
  starcal_sigma_f64 g{};
  g.has_sigma = 7u;
  EXPECT_EQ(starcal_f64_correct_weighted(s64.get(), 100.0, 100.0, &a, &g), STARCAL_STAR_NO_TABLE);
  EXPECT_EQ(g.has_sigma, 0u);
  EXPECT_EQ(g.x_arcsec, 0.0);
  ASSERT_EQ(starcal_f64_load_and_activate(s64.get(), t.data(), t.size()), STARCAL_TABLE_OK);
  ASSERT_EQ(starcal_f32_load_and_activate(s32.get(), t.data(), t.size()), STARCAL_TABLE_OK);
  ASSERT_EQ(starcal_fixed_load_and_activate(sq.get(), t.data(), t.size()), STARCAL_TABLE_OK);
  int with_sigma = 0;
  for (std::size_t k = 0; k < kStars; ++k) {
    const double x = starcal_golden_stars_f64[k].x_px, y = starcal_golden_stars_f64[k].y_px;
    starcal_star_f64 p{}, w{};
    starcal_sigma_f64 gw{};
    const std::uint8_t st = starcal_f64_correct(s64.get(), x, y, &p);
    EXPECT_EQ(starcal_f64_correct_weighted(s64.get(), x, y, &w, &gw), st);
    EXPECT_EQ(std::memcmp(&p, &w, sizeof p), 0) << "star " << k;
    starcal_star_f32 w32{};
    starcal_sigma_f32 g32{};
    starcal_f32_correct_weighted(s32.get(), static_cast<float>(x), static_cast<float>(y), &w32, &g32);
    starcal_star_fixed wq{};
    starcal_sigma_fixed gq{};
    starcal_fixed_correct_weighted(sq.get(), fl::fixed_from_double<16>(x).raw(), fl::fixed_from_double<16>(y).raw(), &wq, &gq);
    if (gw.has_sigma == 0u) {
      EXPECT_EQ(gw.x_arcsec, 0.0);
      continue;
    }
    ++with_sigma;
    EXPECT_GE(gw.x_arcsec, 1.0);
    EXPECT_LT(gw.x_arcsec, 1.0 + static_cast<double>(cells) / 8.0);
    // The same σ in every runtime (the cell is the same for stars off an edge).
    if (g32.has_sigma != 0u && gq.has_sigma != 0u && gw.x_arcsec == static_cast<double>(g32.x_arcsec)) {
      EXPECT_EQ(static_cast<double>(gq.x_q16) / 65536.0, gw.x_arcsec) << "star " << k;
      EXPECT_EQ(static_cast<double>(gq.y_q16) / 65536.0, gw.y_arcsec) << "star " << k;
    }
  }
  EXPECT_GT(with_sigma, static_cast<int>(kStars) / 2);
  // The plain golden table: no σ, flag 0, and the same star.
  ASSERT_EQ(starcal_f64_load_and_activate(s64.get(), starcal_golden_table_f64, starcal_golden_table_f64_size),
            STARCAL_TABLE_OK);
  starcal_star_f64 p{}, w{};
  starcal_sigma_f64 gw{};
  gw.has_sigma = 1u;
  starcal_f64_correct(s64.get(), 300.0, 400.0, &p);
  starcal_f64_correct_weighted(s64.get(), 300.0, 400.0, &w, &gw);
  EXPECT_EQ(std::memcmp(&p, &w, sizeof p), 0);
  EXPECT_EQ(gw.has_sigma, 0u);
  EXPECT_EQ(gw.y_arcsec, 0.0);
}
