// Cost probe firmware (Cortex-M7, Cortex-M3): counts the instructions the
// flight runtime executes on the target, for each scalar kind built
// (STARCAL_COST_F64 / _F32 / _FIXED):
//   per star : correct_star() called once per star over the golden query
//              centroids (tests/firmware/golden/), repeated kRounds times;
//   load     : load + activate + verify of the golden 10 x 10 node table
//              into a store of exactly that capacity;
//   stages   : where a load goes: the steps of decode_table run one at a
//              time on the same bytes (the fields, the stored geometry, the
//              plausibility checks, the lookup grid) and one pass of the
//              decoded table's CRC (a load makes one, verify() another).
// Counting: run under `qemu-system-arm -icount shift=0` (one virtual
// nanosecond per guest instruction), where SysTick on the processor clock
// (25 MHz on the MPS2 boards) advances one tick per 40 instructions,
// deterministically. Each figure is the difference of two SysTick readings
// minus the same readings around the same loop calling an empty function
// with the same signature (the call, the loop and the result store), so that
// only the runtime's own work remains.
// Prints `cost <key> <instructions x 10>` lines that
// tests/firmware/target-cost.cmake turns into target-cost.json, and the
// harness's closing line (plausibility of what it measured).
#include <cstddef>
#include <cstdint>
#include <cstdio>

#include "harness.hpp"
#include "starcal/flight/runtime.hpp"

#include "golden/golden_types.h"
#include "golden/stars_f64.h"
#if STARCAL_COST_F64
#define starcal_golden_table_f64_IMPLEMENTATION
#include "golden/table_f64.h"
#endif
#if STARCAL_COST_F32
#define starcal_golden_table_f32_IMPLEMENTATION
#include "golden/table_f32.h"
#endif
#if STARCAL_COST_FIXED
#define starcal_golden_table_fixed_IMPLEMENTATION
#include "golden/table_fixed.h"
#endif

namespace fl = starcal::flight;

namespace {

constexpr std::size_t kStars = sizeof(starcal_golden_stars_f64) / sizeof(starcal_golden_stars_f64[0]);
constexpr int kRounds = 24;                      // 24 x 92 stars: above 2000 stars per figure
constexpr std::uint32_t kInstrPerTick = 40u;     // 1 GHz virtual clock (icount 0) / 25 MHz SysTick

// SysTick (ARMv7-M system control space).
volatile std::uint32_t& syst_csr() { return *reinterpret_cast<volatile std::uint32_t*>(0xE000E010u); }
volatile std::uint32_t& syst_rvr() { return *reinterpret_cast<volatile std::uint32_t*>(0xE000E014u); }
volatile std::uint32_t& syst_cvr() { return *reinterpret_cast<volatile std::uint32_t*>(0xE000E018u); }

void systick_start() {
  syst_rvr() = 0x00FFFFFFu;
  syst_cvr() = 0u;
  syst_csr() = 5u;  // enable, processor clock, no interrupt
}
/// The counter counts down, 24 bits wide: every measured span stays far
/// below 2^24 ticks (671 M instructions).
std::uint32_t ticks_between(std::uint32_t a, std::uint32_t b) { return (a - b) & 0x00FFFFFFu; }

template <typename T>
using Store = fl::TableStore<T, 10, 10>;
template <typename T>
using Out = fl::CorrectedStar<T, typename fl::TableRepr<T>::Vec>;

// Not inlined, not analysed across the call: the loop around them is the
// same machine code for the work and for the empty reference.
template <typename T>
__attribute__((noinline, noipa)) void correct_one(const typename Store<T>::Table* t, T x, T y, Out<T>* out) {
  *out = fl::correct_star(*t, x, y);
}
template <typename T>
__attribute__((noinline, noipa)) void correct_none(const typename Store<T>::Table* t, T x, T y, Out<T>* out) {
  (void)t;
  (void)x;
  (void)y;
  (void)out;
}
template <typename T>
__attribute__((noinline, noipa)) int load_verify(Store<T>* st, const std::uint8_t* b, std::size_t n) {
  const int s = static_cast<int>(st->load_and_activate(b, n));
  return s != 0 ? s : static_cast<int>(st->verify());
}
template <typename T>
__attribute__((noinline, noipa)) int load_none(Store<T>* st, const std::uint8_t* b, std::size_t n) {
  (void)st;
  (void)b;
  (void)n;
  return 0;
}

/// Ticks of kRounds passes over the query centroids through fn.
template <typename T>
std::uint32_t star_ticks(void (*fn)(const typename Store<T>::Table*, T, T, Out<T>*),
                         const typename Store<T>::Table* t, const T* xs, const T* ys, Out<T>* sink) {
  const std::uint32_t a = syst_cvr();
  for (int r = 0; r < kRounds; ++r) {
    for (std::size_t k = 0; k < kStars; ++k) fn(t, xs[k], ys[k], sink);
  }
  const std::uint32_t b = syst_cvr();
  return ticks_between(a, b);
}

/// Prints the instruction count x 10 (one decimal without float printing).
void report(const char* key, std::uint32_t work_ticks, std::uint32_t empty_ticks, std::uint32_t count) {
  const std::int64_t net = (static_cast<std::int64_t>(work_ticks) - empty_ticks) * kInstrPerTick;
  const std::int64_t tenths = (net * 10 + count / 2) / count;
  std::printf("cost %s %ld\n", key, static_cast<long>(tenths));
  std::printf("  %s: %ld.%ld instructions (%lu ticks, %lu empty, over %lu)\n", key, static_cast<long>(tenths / 10),
              static_cast<long>(tenths % 10), static_cast<unsigned long>(work_ticks),
              static_cast<unsigned long>(empty_ticks), static_cast<unsigned long>(count));
}

/// The stages of a load, each alone (decode_table's steps; `scratch` is a
/// table the stage may write). Not inlined, like load_verify.
template <typename T>
using Table = typename Store<T>::Table;
template <typename T>
__attribute__((noinline, noipa)) int stage_fields(const std::uint8_t* b, std::size_t n, Table<T>* scratch) {
  starcal::common::TableHeader h;
  return static_cast<int>(fl::detail::decode_fields(b, n, *scratch, h));
}
template <typename T>
__attribute__((noinline, noipa)) int stage_geometry(const std::uint8_t* b, const starcal::common::TableHeader* h) {
  return static_cast<int>(fl::detail::check_stored_geometry(b, *h));
}
template <typename T>
__attribute__((noinline, noipa)) int stage_plausibility(const std::uint8_t* b, const starcal::common::TableHeader* h) {
  return static_cast<int>(fl::detail::check_table_plausible(b, *h));
}
template <typename T>
__attribute__((noinline, noipa)) int stage_grid(Table<T>* t) {
  fl::detail::build_lookup_grid(*t, t->scurve.bins != 0 ? fl::detail::kScurveGridMarginPx : 0);
  return t->grid_nx;
}
template <typename T>
__attribute__((noinline, noipa)) int stage_crc(const Table<T>* t) {
  return static_cast<int>(fl::decoded_checksum(*t).b & 1u);
}
__attribute__((noinline, noipa)) int stage_none(const void* p) {
  (void)p;
  return 0;
}
/// Ticks of one call of fn, less those of the empty stage.
template <typename F>
std::uint32_t stage_ticks(F fn) {
  std::uint32_t a = syst_cvr();
  volatile int r = fn();
  std::uint32_t b = syst_cvr();
  const std::uint32_t work = ticks_between(a, b);
  a = syst_cvr();
  r = stage_none(nullptr);
  b = syst_cvr();
  (void)r;
  const std::uint32_t empty = ticks_between(a, b);
  return work > empty ? work - empty : 0u;
}
template <typename T>
void measure_stages(const char* name, const std::uint8_t* bytes, std::size_t len, const Table<T>& active) {
  static Table<T> scratch;
  starcal::common::TableHeader h;
  if (starcal::common::parse_table_header(bytes, len, h) != starcal::common::TableStatus::kOk) return;
  std::uint32_t ticks[5] = {};
  ticks[0] = stage_ticks([&] { return stage_fields<T>(bytes, len, &scratch); });
  ticks[1] = stage_ticks([&] { return stage_geometry<T>(bytes, &h); });
  ticks[2] = stage_ticks([&] { return stage_plausibility<T>(bytes, &h); });
  scratch = active;  // the grid is built again on a copy of the loaded table
  ticks[3] = stage_ticks([&] { return stage_grid<T>(&scratch); });
  ticks[4] = stage_ticks([&] { return stage_crc<T>(&active); });
  const char* stage[5] = {"fields", "geometry", "plausibility", "grid", "crc"};
  char key[64];
  for (int k = 0; k < 5; ++k) {
    std::snprintf(key, sizeof key, "load_stage.%s.%s", stage[k], name);
    report(key, ticks[k], 0u, 1u);
  }
}
template <typename T>
T to_scalar(double v) {
  if constexpr (fl::TableRepr<T>::kFixed) {
    // Q16, rounded to nearest (set-up only, outside the counted spans).
    return T::from_raw(static_cast<std::int32_t>(v * 65536.0 + (v < 0 ? -0.5 : 0.5)));
  } else {
    return static_cast<T>(v);
  }
}

template <typename T>
void measure(starcal::fwtest::Harness& h, const char* name, const std::uint8_t* bytes, std::size_t len) {
  static Store<T> store;
  char key[48];
  // load + activate + verify: the first load into an empty store, then one
  // reload (the inactive slot, the same work); the figure is their mean.
  std::uint32_t a = syst_cvr();
  int s = load_verify<T>(&store, bytes, len);
  s |= load_verify<T>(&store, bytes, len);
  std::uint32_t b = syst_cvr();
  const std::uint32_t work = ticks_between(a, b);
  a = syst_cvr();
  s |= load_none<T>(&store, bytes, len);
  s |= load_none<T>(&store, bytes, len);
  b = syst_cvr();
  h.check(s == 0, name);
  std::snprintf(key, sizeof key, "load_instructions.%s", name);
  report(key, work, ticks_between(a, b), 2u);
  h.check(work > 0u, "load ticks > 0");

  static T xs[kStars], ys[kStars];
  for (std::size_t k = 0; k < kStars; ++k) {
    xs[k] = to_scalar<T>(starcal_golden_stars_f64[k].x_px);
    ys[k] = to_scalar<T>(starcal_golden_stars_f64[k].y_px);
  }
  auto reader = store.acquire();
  if (!h.check(reader.table() != nullptr, "active table")) return;
  measure_stages<T>(name, bytes, len, *reader.table());
  static Out<T> sink;
  const std::uint32_t w = star_ticks<T>(&correct_one<T>, reader.table(), xs, ys, &sink);
  const std::uint32_t e = star_ticks<T>(&correct_none<T>, reader.table(), xs, ys, &sink);
  h.check(w > e, "per-star work above the empty loop");
  std::snprintf(key, sizeof key, "instructions_per_star.%s", name);
  report(key, w, e, static_cast<std::uint32_t>(kRounds * kStars));
}

}  // namespace

int main() {
  starcal::fwtest::Harness h;
  systick_start();
  // Without -icount the counter does not advance: a silent zero would pass
  // for a free runtime, so stop here instead.
  const std::uint32_t t0 = syst_cvr();
  for (volatile int k = 0; k < 2000; ++k) {
  }
  if (!h.check(ticks_between(t0, syst_cvr()) > 0u, "SysTick advances (run with -icount shift=0)")) return h.finish();
  std::printf("starcal cost probe: %d query centroids x %d rounds\n", static_cast<int>(kStars), kRounds);
#if STARCAL_COST_F64
  measure<double>(h, "f64", starcal_golden_table_f64, sizeof starcal_golden_table_f64);
#endif
#if STARCAL_COST_F32
  measure<float>(h, "f32", starcal_golden_table_f32, sizeof starcal_golden_table_f32);
#endif
#if STARCAL_COST_FIXED
  measure<fl::FixedPx>(h, "fixed", starcal_golden_table_fixed, sizeof starcal_golden_table_fixed);
#endif
  return h.finish();
}
