// The correction path alone, linked as a firmware image with no printf: load
// the embedded golden table(s), correct every golden centroid, exit with the
// number of unexpected statuses. check-symbols.cmake then proves the linked
// image has no heap (malloc/free, operator new/delete) and no exception
// unwinding (__cxa_*, personality routines, _Unwind_*). The harness image
// (golden_test) is checked too, but its printf comes from the C library;
// this image shows what the runtime itself needs.
#include <cstddef>
#include <cstdint>

#include "starcal/flight/runtime.hpp"

#include "golden/golden_types.h"
#include "golden/stars_f64.h"
#if STARCAL_GOLDEN_F64
#define starcal_golden_table_f64_IMPLEMENTATION
#include "golden/table_f64.h"
#endif
#if STARCAL_GOLDEN_F32
#define starcal_golden_table_f32_IMPLEMENTATION
#include "golden/table_f32.h"
#endif
#if STARCAL_GOLDEN_FIXED
#define starcal_golden_table_fixed_IMPLEMENTATION
#include "golden/table_fixed.h"
#endif

namespace fl = starcal::flight;
namespace {
constexpr std::size_t kN = sizeof(starcal_golden_stars_f64) / sizeof(starcal_golden_stars_f64[0]);
#if STARCAL_GOLDEN_F64
fl::TableStore<double, 16, 16> store_f64;
#endif
#if STARCAL_GOLDEN_F32
fl::TableStore<float, 16, 16> store_f32;
#endif
#if STARCAL_GOLDEN_FIXED
fl::TableStore<fl::FixedPx, 16, 16> store_fixed;
#endif
}  // namespace

int main() {
  int bad = 0;
#if STARCAL_GOLDEN_F64
  if (store_f64.load_and_activate(starcal_golden_table_f64, sizeof starcal_golden_table_f64) !=
      starcal::common::TableStatus::kOk)
    ++bad;
  if (const auto* t = store_f64.active_unguarded()) {
    for (std::size_t k = 0; k < kN; ++k) {
      const auto c = fl::correct_star(*t, starcal_golden_stars_f64[k].x_px, starcal_golden_stars_f64[k].y_px);
      if (c.status != starcal_golden_stars_f64[k].status) ++bad;
    }
  }
#endif
#if STARCAL_GOLDEN_F32
  if (store_f32.load_and_activate(starcal_golden_table_f32, sizeof starcal_golden_table_f32) !=
      starcal::common::TableStatus::kOk)
    ++bad;
  if (const auto* t = store_f32.active_unguarded()) {
    float x[kN], y[kN];
    fl::CorrectedStar<float, float> out[kN];
    for (std::size_t k = 0; k < kN; ++k) {
      x[k] = static_cast<float>(starcal_golden_stars_f64[k].x_px);
      y[k] = static_cast<float>(starcal_golden_stars_f64[k].y_px);
    }
    if (fl::correct_batch(*t, x, y, kN, out) != kN) ++bad;
    static fl::StarFrame<float, kN> frame;
    if (fl::correct_frame(*t, x, y, kN, frame) != kN) ++bad;
    if (store_f32.verify() != starcal::common::TableStatus::kOk) ++bad;
  }
#endif
#if STARCAL_GOLDEN_FIXED
  if (store_fixed.load_and_activate(starcal_golden_table_fixed, sizeof starcal_golden_table_fixed) !=
      starcal::common::TableStatus::kOk)
    ++bad;
  if (const auto* t = store_fixed.active_unguarded()) {
    fl::FixedPx x[kN], y[kN];
    fl::CorrectedStar<fl::FixedPx, fl::FixedUnit> out[kN];
    for (std::size_t k = 0; k < kN; ++k) {  // integer-only conversion: Q16 of the centroid in 1/256 px steps
      x[k] = fl::FixedPx::from_raw(static_cast<std::int32_t>(k * 11u * 65536u + 12345u));
      y[k] = fl::FixedPx::from_raw(static_cast<std::int32_t>(k * 10u * 65536u + 54321u));
    }
    if (fl::correct_batch(*t, x, y, kN, out) != kN) ++bad;
    static fl::StarFrame<fl::FixedPx, kN> frame;
    if (fl::correct_frame(*t, x, y, kN, frame) != kN) ++bad;
    if (store_fixed.verify() != starcal::common::TableStatus::kOk) ++bad;
  }
#endif
  return bad;
}
