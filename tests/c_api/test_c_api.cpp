// The C interface (starcal/flight/starcal.h) from C++: every function, the
// table-management contract (load into the inactive slot, activate, verify,
// a refused load leaves the active table alone), and answers bit-identical
// to the C++ runtime on the golden tables. ctest names: c_api.CApi.*
#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>
#include <limits>
#include <memory>
#include <new>
#include <vector>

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
  for (int v = 0; v <= STARCAL_TABLE_NOTHING_TO_ACTIVATE; ++v) {
    EXPECT_STREQ(starcal_table_status_name(static_cast<starcal_table_status>(v)),
                 sc::table_status_name(static_cast<sc::TableStatus>(v)));
  }
  EXPECT_STREQ(starcal_table_status_name(STARCAL_TABLE_BAD_CRC), "bad_crc");
  EXPECT_STREQ(starcal_table_status_name(static_cast<starcal_table_status>(17)), "unknown");
  // (values outside the enumeration's range, e.g. 256 or -1, can only come from
  // C: c_api_golden.c checks them)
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

}  // namespace

// ---- per-frame temperature -------------------------------------------------

#include "support/synthetic_table.hpp"

namespace {

template <typename S, typename CStore, typename CFrame, typename CStar, typename Init, typename Load, typename Act,
          typename MakeFrame, typename InFrame, typename Correct>
void check_frames(sc::ScalarKind kind, Init init, Load load, Act activate, MakeFrame make_frame, InFrame in_frame,
                  Correct correct, S t_in, S t_out, S t_nan, bool has_nan) {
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
  fl::ThermalFrame<S> o;
  ASSERT_EQ(fl::frame_optics(t, t_in, o), sc::TableStatus::kOk);
  for (int k = 0; k < 64; ++k) {
    const double x = 7.1 + 15.9 * k, y = 1010.3 - 14.7 * k;
    S xs{}, ys{};
    if constexpr (std::is_same<S, fl::FixedPx>::value) {
      xs = fl::fixed_from_double<16>(x);
      ys = fl::fixed_from_double<16>(y);
    } else {
      xs = static_cast<S>(x);
      ys = static_cast<S>(y);
    }
    // In the frame, and without one (the table's own optics).
    const auto want = fl::correct_star(t, o, xs, ys);
    const auto want_plain = fl::correct_star(t, xs, ys);
    CStar got{}, plain{};
    if constexpr (std::is_same<S, fl::FixedPx>::value) {
      in_frame(store.get(), &frame, xs.raw(), ys.raw(), &got);
      correct(store.get(), xs.raw(), ys.raw(), &plain);
      for (const auto& [c, r] : {std::pair{got, want}, std::pair{plain, want_plain}}) {
        EXPECT_EQ(c.vx_q30, r.v.x.raw()) << k;
        EXPECT_EQ(c.vy_q30, r.v.y.raw()) << k;
        EXPECT_EQ(c.vz_q30, r.v.z.raw()) << k;
        EXPECT_EQ(c.x_q16, r.x_px.raw()) << k;
        EXPECT_EQ(c.y_q16, r.y_px.raw()) << k;
      }
    } else {
      in_frame(store.get(), &frame, xs, ys, &got);
      correct(store.get(), xs, ys, &plain);
      for (const auto& [c, r] : {std::pair{got, want}, std::pair{plain, want_plain}}) {
        EXPECT_EQ(bits(c.vx), bits(r.v.x)) << k;
        EXPECT_EQ(bits(c.vy), bits(r.v.y)) << k;
        EXPECT_EQ(bits(c.vz), bits(r.v.z)) << k;
        EXPECT_EQ(bits(c.x_px), bits(r.x_px)) << k;
        EXPECT_EQ(bits(c.y_px), bits(r.y_px)) << k;
      }
    }
    EXPECT_EQ(got.status, want.status) << k;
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
  check_frames<double, starcal_store_f64, starcal_frame_f64, starcal_star_f64>(
      sc::ScalarKind::kF64, starcal_f64_init, starcal_f64_load, starcal_f64_activate, starcal_f64_frame,
      starcal_f64_correct_in_frame, starcal_f64_correct, 33.5, 80.0, std::numeric_limits<double>::quiet_NaN(), true);
  check_frames<float, starcal_store_f32, starcal_frame_f32, starcal_star_f32>(
      sc::ScalarKind::kF32, starcal_f32_init, starcal_f32_load, starcal_f32_activate, starcal_f32_frame,
      starcal_f32_correct_in_frame, starcal_f32_correct, 33.5f, -40.0f, std::numeric_limits<float>::infinity(), true);
  check_frames<fl::FixedPx, starcal_store_fixed, starcal_frame_fixed, starcal_star_fixed>(
      sc::ScalarKind::kFixed, starcal_fixed_init, starcal_fixed_load, starcal_fixed_activate,
      [](const starcal_store_fixed* s, fl::FixedPx t, starcal_frame_fixed* f) { return starcal_fixed_frame(s, t.raw(), f); },
      starcal_fixed_correct_in_frame, starcal_fixed_correct, fl::fixed_from_double<16>(33.5),
      fl::fixed_from_double<16>(70.0), fl::FixedPx{}, false);
}
