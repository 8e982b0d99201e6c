// Golden-vector checks of the flight runtime, shared by the bare-metal test
// firmware (golden_test.cpp, harness.hpp) and the GoogleTest bit-identity
// test (tests/flight/test_golden_bits.cpp).
//
// The golden data (tests/firmware/golden/, regenerated and compared by the
// host ctest firmware.golden_up_to_date) are two sets of three packed tables
// written on x86-64, embedded with `starcal export-c`, and for each the
// results of the flight runtime on x86-64 (`starcal apply --scalar KIND`)
// for the same query centroids: the plain set (`starcal fit --scalar
// f64|f32|fixed`, format version 1) and the S-curve set (the same tables
// with a known pixel-phase correction added as an S-curve block, format
// version 2; golden_scurve.cpp), and the thermal sets (the same tables with
// a fixed temperature model added as a thermal block, golden_thermal.cpp,
// corrected with the optics of a frame at 31.5 °C inside the calibrated
// range, 65 °C at the end of the margin, and 90 °C beyond it: clamped, and
// every star flagged). A non-finite temperature must be refused, leaving
// the frame as it was.
//
// Per kind K (table of kind K in the runtime of scalar K):
//   status                     == golden status (exact)
//   f64   : |v - golden_f64|    <= 1e-12 per component (host double)
//   f32   : v bit-identical to golden_f32, and angle error vs v_double <= 0.02 arcsec
//   fixed : raw Q30 bit-identical to golden_fixed, angle error vs v_double <= 0.005 arcsec
// (angle error: max(|ΔLx|, |ΔLy|) of the paper's eqs. 11-12)
// where v_double is the host's double runtime on the SAME table (rvx..rvz)
// (0.02″ / 0.005″: the runtime's documented bounds against double;
// the f32/fixed tables' own quantisation is not part of that bound).
// Bit identity of float needs IEEE-754 single arithmetic without fused
// multiply-add contraction: every build of this code uses -ffp-contract=off
// (toolchains/*.cmake, tests/CMakeLists.txt flight-tests section).
// correct_batch() must give the same bits as correct_star() star by star.
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <type_traits>

#include "starcal/flight/fixed_convert.hpp"
#include "starcal/common/byte_order.hpp"
#include "starcal/flight/runtime.hpp"

// The golden tables are defined here (export-c's single-header form): include
// this header from one translation unit per program.
#include "golden/golden_types.h"
#include "golden/stars_f64.h"
#include "golden/stars_scurve_f64.h"
#include "golden/stars_thermal_inside_f64.h"
#include "golden/stars_thermal_margin_f64.h"
#include "golden/stars_thermal_outside_f64.h"
#if STARCAL_GOLDEN_F64
#define starcal_golden_table_f64_IMPLEMENTATION
#include "golden/table_f64.h"
#define starcal_golden_table_scurve_f64_IMPLEMENTATION
#include "golden/table_scurve_f64.h"
#define starcal_golden_table_thermal_f64_IMPLEMENTATION
#include "golden/table_thermal_f64.h"
#endif
#if STARCAL_GOLDEN_F32
#include "golden/stars_f32.h"
#include "golden/stars_scurve_f32.h"
#include "golden/stars_thermal_inside_f32.h"
#include "golden/stars_thermal_margin_f32.h"
#include "golden/stars_thermal_outside_f32.h"
#define starcal_golden_table_f32_IMPLEMENTATION
#include "golden/table_f32.h"
#define starcal_golden_table_scurve_f32_IMPLEMENTATION
#include "golden/table_scurve_f32.h"
#define starcal_golden_table_thermal_f32_IMPLEMENTATION
#include "golden/table_thermal_f32.h"
#endif
#if STARCAL_GOLDEN_FIXED
#include "golden/stars_fixed.h"
#include "golden/stars_scurve_fixed.h"
#include "golden/stars_thermal_inside_fixed.h"
#include "golden/stars_thermal_margin_fixed.h"
#include "golden/stars_thermal_outside_fixed.h"
#define starcal_golden_table_fixed_IMPLEMENTATION
#include "golden/table_fixed.h"
#define starcal_golden_table_scurve_fixed_IMPLEMENTATION
#include "golden/table_scurve_fixed.h"
#define starcal_golden_table_thermal_fixed_IMPLEMENTATION
#include "golden/table_thermal_fixed.h"
#endif

namespace starcal::golden {

namespace fl = starcal::flight;

inline constexpr std::size_t kCapNx = 16;  // capacity: the golden mesh is 10 x 10 nodes
inline constexpr std::size_t kCapNy = 16;
inline constexpr double kArcsec = 4.84813681109536e-06;  // rad
inline constexpr double kTolF64 = 1e-12;                 // per component, vs host double
inline constexpr double kTolF32 = 0.02 * kArcsec;        // |v - v_f64|
inline constexpr double kTolFixed = 0.005 * kArcsec;

inline constexpr std::size_t kStars = sizeof(starcal_golden_stars_f64) / sizeof(starcal_golden_stars_f64[0]);

/// Angle error of a against the double vector of g (double runtime, same
/// table), as the paper's eqs. 11-12 define it: max(|ΔLx|, |ΔLy|) with
/// ΔLx = (Lc2 - Lr2)/Lr3, ΔLy = (Lc1 - Lr1)/Lr3.
inline double dist3(double ax, double ay, double az, const starcal_golden_star& g) {
  (void)az;
  const double elx = (ay - g.rvy) / g.rvz;
  const double ely = (ax - g.rvx) / g.rvz;
  return std::fmax(std::fabs(elx), std::fabs(ely));
}
inline std::uint32_t bits(float v) { return starcal::common::f32_bits(v); }
inline std::uint64_t bits(double v) { return starcal::common::f64_bits(v); }
inline void print_max(const char* what, double max_rad, double tol_rad) {
  std::printf("  %-28s max %.3e arcsec (bound %.3e)\n", what, max_rad / kArcsec, tol_rad / kArcsec);
}

/// One golden table of a kind with its stars, and the f64 stars of the
/// same set (the same query centroids).
struct GoldenSet {
  const unsigned char* table;
  std::size_t size;
  const starcal_golden_star* stars;
  const starcal_golden_star* f64_stars;
  const char* name;
  bool thermal = false;       ///< correct with the optics of a frame at temperature_c
  double temperature_c = 0.0;
};

/// The temperatures of the thermal sets (make-golden.sh applies the same).
inline constexpr double kThermalInsideC = 31.5, kThermalMarginC = 65.0, kThermalOutsideC = 90.0;

/// The frame of a set (the table's own optics for a set without a
/// temperature), and the checks of a non-finite temperature.
template <typename Report, typename Table, typename Scalar>
fl::FrameOptics<Scalar> set_optics(Report& r, const Table& t, const GoldenSet& set, Scalar temperature) {
  fl::FrameOptics<Scalar> o;
  r.check(fl::optics_at(t, temperature, o) == common::TableStatus::kOk, "optics at the set's temperature");
  if constexpr (!std::is_same<Scalar, fl::FixedPx>::value) {
    fl::FrameOptics<Scalar> kept = o;
    r.check(fl::optics_at(t, static_cast<Scalar>(NAN), kept) == common::TableStatus::kNonFinite &&
                std::memcmp(&kept, &o, sizeof o) == 0,
            "non-finite temperature refused, frame kept");
  }
  (void)set;
  return o;
}

/// One star of a set: with the frame's optics for a thermal set, else the table's.
template <typename Table, typename Scalar>
auto set_star(const Table& t, const GoldenSet& set, const fl::FrameOptics<Scalar>& o, Scalar x, Scalar y) {
  return set.thermal ? fl::correct_star(t, o, x, y) : fl::correct_star(t, x, y);
}

// Tables in static storage: a TableStore is two decoded slots (no heap, and
// too large for a small firmware stack).
template <typename Scalar>
fl::TableStore<Scalar, kCapNx, kCapNy>& store() {
  static fl::TableStore<Scalar, kCapNx, kCapNy> s;
  return s;
}

/// f64 runtime on the f64 table against the host's double results.
/// `limit`: check the first `limit` stars only (0 = all).
#if STARCAL_GOLDEN_F64
template <typename Report>
void check_f64_set(Report& r, const GoldenSet& set, std::size_t limit) {
  std::printf("  f64, %s set:\n", set.name);
  auto& st = store<double>();
  r.check(st.load_and_activate(set.table, set.size) == common::TableStatus::kOk,
          "f64: table loads");
  auto reader = st.acquire();
  if (!r.check(reader.table() != nullptr, "f64: active table")) return;
  const auto& t = *reader.table();
  const fl::FrameOptics<double> o = set_optics(r, t, set, set.temperature_c);
  const std::size_t n = (limit == 0 || limit > kStars) ? kStars : limit;
  double worst = 0.0;
  int exact = 0;
  for (std::size_t k = 0; k < n; ++k) {
    const starcal_golden_star& g = set.stars[k];
    const auto c = set_star(t, set, o, g.x_px, g.y_px);
    const int i = static_cast<int>(k);
    r.check(c.status == g.status, "f64: status", i);
    const double e = std::fmax(std::fabs(c.v.x - g.vx), std::fmax(std::fabs(c.v.y - g.vy), std::fabs(c.v.z - g.vz)));
    worst = std::fmax(worst, e);
    r.check_near(e, kTolF64, "f64: vector vs host double", i);
    if (bits(c.v.x) == bits(g.vx) && bits(c.v.y) == bits(g.vy) && bits(c.v.z) == bits(g.vz)) ++exact;
  }
  std::printf("  f64: %d of %d vectors bit-identical to the host's\n", exact, static_cast<int>(n));
  print_max("f64 vs host double", worst, kTolF64);
}

/// Every golden set (plain, S-curve, thermal at three temperatures) in the f64 runtime.
template <typename Report>
void check_f64(Report& r, std::size_t limit = 0) {
  const GoldenSet plain{starcal_golden_table_f64, sizeof starcal_golden_table_f64, starcal_golden_stars_f64,
                        starcal_golden_stars_f64, "plain"};
  const GoldenSet scurve{starcal_golden_table_scurve_f64, sizeof starcal_golden_table_scurve_f64,
                         starcal_golden_stars_scurve_f64, starcal_golden_stars_scurve_f64, "S-curve"};
  check_f64_set(r, plain, limit);
  check_f64_set(r, scurve, limit);
  const GoldenSet inside{starcal_golden_table_thermal_f64, sizeof starcal_golden_table_thermal_f64,
                         starcal_golden_stars_thermal_inside_f64, starcal_golden_stars_thermal_inside_f64,
                         "thermal 31.5 C", true, kThermalInsideC};
  const GoldenSet margin{starcal_golden_table_thermal_f64, sizeof starcal_golden_table_thermal_f64,
                         starcal_golden_stars_thermal_margin_f64, starcal_golden_stars_thermal_margin_f64,
                         "thermal 65 C", true, kThermalMarginC};
  const GoldenSet outside{starcal_golden_table_thermal_f64, sizeof starcal_golden_table_thermal_f64,
                          starcal_golden_stars_thermal_outside_f64, starcal_golden_stars_thermal_outside_f64,
                          "thermal 90 C", true, kThermalOutsideC};
  check_f64_set(r, inside, limit);
  check_f64_set(r, margin, limit);
  check_f64_set(r, outside, limit);
}
#endif

#if STARCAL_GOLDEN_F32
template <typename Report>
void check_f32_set(Report& r, const GoldenSet& set, std::size_t limit) {
  std::printf("  f32, %s set:\n", set.name);
  auto& st = store<float>();
  r.check(st.load_and_activate(set.table, set.size) == common::TableStatus::kOk,
          "f32: table loads");
  auto reader = st.acquire();
  if (!r.check(reader.table() != nullptr, "f32: active table")) return;
  const auto& t = *reader.table();
  const fl::FrameOptics<float> o = set_optics(r, t, set, static_cast<float>(set.temperature_c));
  const std::size_t n = (limit == 0 || limit > kStars) ? kStars : limit;
  float xs[kStars], ys[kStars];
  fl::CorrectedStar<float, float> batch[kStars];
  double worst = 0.0;
  for (std::size_t k = 0; k < n; ++k) {
    const starcal_golden_star& g = set.stars[k];
    const starcal_golden_star& d = set.f64_stars[k];
    const int i = static_cast<int>(k);
    r.check(g.x_px == d.x_px && g.y_px == d.y_px, "f32: same query as f64", i);
    xs[k] = static_cast<float>(g.x_px);
    ys[k] = static_cast<float>(g.y_px);
    const auto c = set_star(t, set, o, xs[k], ys[k]);
    r.check(c.status == g.status, "f32: status", i);
    r.check(bits(c.v.x) == bits(static_cast<float>(g.vx)) && bits(c.v.y) == bits(static_cast<float>(g.vy)) &&
                bits(c.v.z) == bits(static_cast<float>(g.vz)),
            "f32: vector bit-identical to x86-64", i);
    const double e = dist3(c.v.x, c.v.y, c.v.z, g);
    worst = std::fmax(worst, e);
    r.check_near(e, kTolF32, "f32: vector vs double", i);
  }
  r.check((set.thermal ? fl::correct_batch(t, o, xs, ys, n, batch) : fl::correct_batch(t, xs, ys, n, batch)) == n,
          "f32: batch count");
  for (std::size_t k = 0; k < n; ++k) {
    const auto c = set_star(t, set, o, xs[k], ys[k]);
    r.check(bits(batch[k].v.x) == bits(c.v.x) && bits(batch[k].v.y) == bits(c.v.y) &&
                bits(batch[k].v.z) == bits(c.v.z) && batch[k].status == c.status,
            "f32: batch == single", static_cast<int>(k));
  }
  const auto nan = fl::correct_star(t, std::nanf(""), 10.0f);
  r.check((nan.status & common::kStarNonFinite) != 0 && nan.v.x == 0.0f && nan.v.z == 0.0f, "f32: NaN input flagged");
  print_max("f32 vs double", worst, kTolF32);
}

/// Every golden set (plain, S-curve, thermal at three temperatures) in the f32 runtime.
template <typename Report>
void check_f32(Report& r, std::size_t limit = 0) {
  const GoldenSet plain{starcal_golden_table_f32, sizeof starcal_golden_table_f32, starcal_golden_stars_f32,
                        starcal_golden_stars_f64, "plain"};
  const GoldenSet scurve{starcal_golden_table_scurve_f32, sizeof starcal_golden_table_scurve_f32,
                         starcal_golden_stars_scurve_f32, starcal_golden_stars_scurve_f64, "S-curve"};
  check_f32_set(r, plain, limit);
  check_f32_set(r, scurve, limit);
  const GoldenSet inside{starcal_golden_table_thermal_f32, sizeof starcal_golden_table_thermal_f32,
                         starcal_golden_stars_thermal_inside_f32, starcal_golden_stars_thermal_inside_f64,
                         "thermal 31.5 C", true, kThermalInsideC};
  const GoldenSet margin{starcal_golden_table_thermal_f32, sizeof starcal_golden_table_thermal_f32,
                         starcal_golden_stars_thermal_margin_f32, starcal_golden_stars_thermal_margin_f64,
                         "thermal 65 C", true, kThermalMarginC};
  const GoldenSet outside{starcal_golden_table_thermal_f32, sizeof starcal_golden_table_thermal_f32,
                          starcal_golden_stars_thermal_outside_f32, starcal_golden_stars_thermal_outside_f64,
                          "thermal 90 C", true, kThermalOutsideC};
  check_f32_set(r, inside, limit);
  check_f32_set(r, margin, limit);
  check_f32_set(r, outside, limit);
}
#endif

#if STARCAL_GOLDEN_FIXED
template <typename Report>
void check_fixed_set(Report& r, const GoldenSet& set, std::size_t limit) {
  std::printf("  fixed, %s set:\n", set.name);
  using fl::FixedPx;
  auto& st = store<FixedPx>();
  r.check(st.load_and_activate(set.table, set.size) == common::TableStatus::kOk,
          "fixed: table loads");
  auto reader = st.acquire();
  if (!r.check(reader.table() != nullptr, "fixed: active table")) return;
  const auto& t = *reader.table();
  const fl::FrameOptics<FixedPx> o = set_optics(r, t, set, fl::fixed_from_double<16>(set.temperature_c));
  const std::size_t n = (limit == 0 || limit > kStars) ? kStars : limit;
  FixedPx xs[kStars], ys[kStars];
  fl::CorrectedStar<FixedPx, fl::FixedUnit> batch[kStars];
  double worst = 0.0;
  for (std::size_t k = 0; k < n; ++k) {
    const starcal_golden_star& g = set.stars[k];
    const starcal_golden_star& d = set.f64_stars[k];
    const int i = static_cast<int>(k);
    r.check(g.x_px == d.x_px && g.y_px == d.y_px, "fixed: same query as f64", i);
    xs[k] = fl::fixed_from_double<16>(g.x_px);
    ys[k] = fl::fixed_from_double<16>(g.y_px);
    const auto c = set_star(t, set, o, xs[k], ys[k]);
    r.check(c.status == g.status, "fixed: status", i);
    r.check(c.v.x.raw() == fl::fixed_from_double<30>(g.vx).raw() &&
                c.v.y.raw() == fl::fixed_from_double<30>(g.vy).raw() &&
                c.v.z.raw() == fl::fixed_from_double<30>(g.vz).raw(),
            "fixed: vector bit-identical to x86-64", i);
    const double e = dist3(fl::to_double(c.v.x), fl::to_double(c.v.y), fl::to_double(c.v.z), g);
    worst = std::fmax(worst, e);
    r.check_near(e, kTolFixed, "fixed: vector vs double", i);
  }
  r.check((set.thermal ? fl::correct_batch(t, o, xs, ys, n, batch) : fl::correct_batch(t, xs, ys, n, batch)) == n,
          "fixed: batch count");
  for (std::size_t k = 0; k < n; ++k) {
    const auto c = set_star(t, set, o, xs[k], ys[k]);
    r.check(batch[k].v.x == c.v.x && batch[k].v.y == c.v.y && batch[k].v.z == c.v.z && batch[k].status == c.status,
            "fixed: batch == single", static_cast<int>(k));
  }
  print_max("fixed vs double", worst, kTolFixed);
}

/// Every golden set (plain, S-curve, thermal at three temperatures) in the fixed runtime.
template <typename Report>
void check_fixed(Report& r, std::size_t limit = 0) {
  const GoldenSet plain{starcal_golden_table_fixed, sizeof starcal_golden_table_fixed, starcal_golden_stars_fixed,
                        starcal_golden_stars_f64, "plain"};
  const GoldenSet scurve{starcal_golden_table_scurve_fixed, sizeof starcal_golden_table_scurve_fixed,
                         starcal_golden_stars_scurve_fixed, starcal_golden_stars_scurve_f64, "S-curve"};
  check_fixed_set(r, plain, limit);
  check_fixed_set(r, scurve, limit);
  const GoldenSet inside{starcal_golden_table_thermal_fixed, sizeof starcal_golden_table_thermal_fixed,
                         starcal_golden_stars_thermal_inside_fixed, starcal_golden_stars_thermal_inside_f64,
                         "thermal 31.5 C", true, kThermalInsideC};
  const GoldenSet margin{starcal_golden_table_thermal_fixed, sizeof starcal_golden_table_thermal_fixed,
                         starcal_golden_stars_thermal_margin_fixed, starcal_golden_stars_thermal_margin_f64,
                         "thermal 65 C", true, kThermalMarginC};
  const GoldenSet outside{starcal_golden_table_thermal_fixed, sizeof starcal_golden_table_thermal_fixed,
                          starcal_golden_stars_thermal_outside_fixed, starcal_golden_stars_thermal_outside_f64,
                          "thermal 90 C", true, kThermalOutsideC};
  check_fixed_set(r, inside, limit);
  check_fixed_set(r, margin, limit);
  check_fixed_set(r, outside, limit);
}
#endif

}  // namespace starcal::golden
