// What a firmware project does with the runtime: embed a table (here the
// f32 golden table written by `starcal export-c`), load it into a
// double-buffered store, and turn a centroid into a star vector. Built by
// both consumer examples (add_subdirectory, find_package) and run by their
// ctests; exits non-zero if the table does not load or the result is off.
#include <cmath>
#include <cstdio>

#include <starcal/flight/runtime.hpp>

#include "../firmware/golden/golden_types.h"
#include "../firmware/golden/stars_f32.h"
#define starcal_golden_table_f32_IMPLEMENTATION  // this file holds the table's one definition
#include "../firmware/golden/table_f32.h"

namespace {
starcal::flight::TableStore<float, 16, 16> store;  // static storage: two decoded slots
}

int main() {
  using starcal::common::TableStatus;
  const TableStatus st = store.load_and_activate(starcal_golden_table_f32, sizeof starcal_golden_table_f32);
  if (st != TableStatus::kOk) {
    std::printf("table refused: %s\n", starcal::common::table_status_name(st));
    return 1;
  }
  const auto reader = store.acquire();  // once per frame
  const starcal_golden_star& g = starcal_golden_stars_f32[70];
  const auto star = starcal::flight::correct_star(*reader.table(), static_cast<float>(g.x_px),
                                                  static_cast<float>(g.y_px));
  std::printf("centroid (%.3f, %.3f) -> L = (%.7f, %.7f, %.7f), status %u\n", g.x_px, g.y_px,
              static_cast<double>(star.v.x), static_cast<double>(star.v.y), static_cast<double>(star.v.z),
              static_cast<unsigned>(star.status));
  const bool ok = star.status == g.status && std::fabs(static_cast<double>(star.v.x) - g.vx) < 1e-6 &&
                  std::fabs(static_cast<double>(star.v.y) - g.vy) < 1e-6 &&
                  std::fabs(static_cast<double>(star.v.z) - g.vz) < 1e-6;
  return ok ? 0 : 1;
}
