// starcal's own rows: the flight runtime (flight/, header-only)
// loaded from the tables pack_table() writes for the fitted sensor, in double,
// float and fixed point:
//   starcal/call/S     one star per call, independent stars (1024 per iteration)
//   starcal/call_exact/S  the same on the table with one folded (disabled)
//                      cell, whose stars take the exact lookup
//   starcal/call_thermal/S  the same with the optics of a frame (optics_at
//                      once per 1024 stars, then correct_star(table, frame, x, y))
//   starcal/latency/S  the next input depends on the previous output
//   starcal/batch/S    flight::correct_batch over 1024 stars (array of structs)
//   starcal/frame/S    flight::correct_frame over 1024 stars (the vectorised
//                      structure-of-arrays batch; its pass-2 share is reported)
//   starcal/load_verify/S  TableStore::load_and_activate + verify of the packed table
//   starcal/load/S, starcal/verify/S  the two parts
#include <benchmark/benchmark.h>

#include <cmath>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "fixture.hpp"
#include "flight_access.hpp"
#include "naive.hpp"
#include "starcal/ground/core/geometry.hpp"
#include "starcal/common/cell_flags.hpp"
#include "starcal/common/table_encoder.hpp"
#include "starcal/ground/table/table_writer.hpp"

namespace starcal::bench {
namespace {

template <typename S>
constexpr int kind_index() {
  if constexpr (std::is_same_v<S, double>) return 0;
  if constexpr (std::is_same_v<S, float>) return 1;
  return 2;
}

template <typename S>
const std::vector<std::uint8_t>& table_bytes() {
  return bench_data_raw().tables[static_cast<std::size_t>(kind_index<S>())];
}

template <typename S>
const Table<S>& active_table() {
  static const auto store = [] {
    auto s = std::make_unique<Store<S>>();
    const auto& b = table_bytes<S>();
    const common::TableStatus st = s->load_and_activate(b.data(), b.size());
    if (st != common::TableStatus::kOk)
      throw std::runtime_error(std::string("bench: table does not load: ") + common::table_status_name(st));
    return s;
  }();
  return *store->active_unguarded();
}

template <typename S>
struct Inputs {
  std::vector<S> x, y;
  Inputs() {
    const BenchData& d = bench_data_raw();
    for (int k = 0; k < kBatch; ++k) {
      x.push_back(to_scalar<S>(d.star_x[static_cast<std::size_t>(k)]));
      y.push_back(to_scalar<S>(d.star_y[static_cast<std::size_t>(k)]));
    }
  }
};

template <typename S>
const Inputs<S>& inputs() {
  static const Inputs<S> in;
  return in;
}

void set_stars(benchmark::State& state) {
  state.counters["stars"] = kBatch;
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()) * kBatch);
}

template <typename S>
void starcal_call_on(benchmark::State& state, const Table<S>& t) {
  const Inputs<S>& in = inputs<S>();
  for (auto _ : state) {
    for (int k = 0; k < kBatch; ++k) {
      Result<S> r = flight::correct_star(t, in.x[static_cast<std::size_t>(k)], in.y[static_cast<std::size_t>(k)]);
      benchmark::DoNotOptimize(r);
    }
  }
  set_stars(state);
}

template <typename S>
void starcal_call(benchmark::State& state) {
  starcal_call_on<S>(state, active_table<S>());
}

/// The fitted model with one cell folded as a bad calibration point folds it
/// (node (3, 5) moved a fraction of a pixel below node (3, 4)), every cell
/// that is then not convex disabled as the fitter disables it: a table whose
/// stars every runtime locates with the exact lookup (TableInfo::exact_lookup).
template <typename S>
const Table<S>& exact_lookup_table() {
  static const auto store = [] {
    ground::CalibrationModel m = bench_data_raw().model;
    auto& z = m.mesh;
    const std::size_t nx = static_cast<std::size_t>(z.nx), c = 5 * nx + 3, a = 4 * nx + 3;
    z.node_x[c] = z.node_x[a] + 0.4;
    z.node_y[c] = z.node_y[a] - 0.36;
    for (std::size_t j = 0; j + 1 < static_cast<std::size_t>(z.ny); ++j) {
      for (std::size_t i = 0; i + 1 < nx; ++i) {
        const std::size_t p = j * nx + i, ring[4] = {p, p + 1, p + nx + 1, p + nx};
        bool convex = true;
        for (std::size_t k = 0; k < 4; ++k) {
          const std::size_t q = ring[(k + 1) % 4], r = ring[(k + 2) % 4], o = ring[k];
          convex = convex && (z.node_x[q] - z.node_x[o]) * (z.node_y[r] - z.node_y[q]) -
                                     (z.node_y[q] - z.node_y[o]) * (z.node_x[r] - z.node_x[q]) > 0.0;
        }
        if (!convex) z.cell_flags[j * (nx - 1) + i] |= common::kCellDisabled;
      }
    }
    constexpr common::ScalarKind kKinds[3] = {common::ScalarKind::kF64, common::ScalarKind::kF32,
                                              common::ScalarKind::kFixed};
    const auto b = ground::pack_table(m, kKinds[kind_index<S>()]);
    auto s = std::make_unique<Store<S>>();
    const common::TableStatus st = s->load_and_activate(b.data(), b.size());
    if (st != common::TableStatus::kOk || s->active_unguarded()->info.exact_lookup == 0u)
      throw std::runtime_error("bench: the folded table does not load with the exact lookup");
    return s;
  }();
  return *store->active_unguarded();
}

/// As starcal_call, on exact_lookup_table(): every star takes the exact
/// lookup (no grid), the cost of a mesh that needs it.
template <typename S>
void starcal_call_exact(benchmark::State& state) {
  starcal_call_on<S>(state, exact_lookup_table<S>());
}

/// As starcal_call, with the optics of a frame at 31.5 °C (the temperature
/// model's per-frame context), made once per 1024 stars inside the loop.
template <typename S>
void starcal_call_thermal(benchmark::State& state) {
  const Table<S>& t = active_table<S>();
  const Inputs<S>& in = inputs<S>();
  flight::FrameOptics<S> o;
  for (auto _ : state) {
    if (flight::optics_at(t, to_scalar<S>(31.5), o) != common::TableStatus::kOk) state.SkipWithError("optics_at");
    benchmark::DoNotOptimize(o);
    for (int k = 0; k < kBatch; ++k) {
      Result<S> r = flight::correct_star(t, o, in.x[static_cast<std::size_t>(k)], in.y[static_cast<std::size_t>(k)]);
      benchmark::DoNotOptimize(r);
    }
  }
  set_stars(state);
}

template <typename S>
void starcal_latency(benchmark::State& state) {
  const Table<S>& t = active_table<S>();
  const Inputs<S>& in = inputs<S>();
  S zero = to_scalar<S>(0.0);
  benchmark::DoNotOptimize(zero);
  Result<S> r{};
  for (auto _ : state) {
    for (int k = 0; k < kBatch; ++k) {
      const auto i = static_cast<std::size_t>(k);
      r = flight::correct_star(t, chain(in.x[i], r, zero), chain(in.y[i], r, zero));
    }
    benchmark::DoNotOptimize(r);
  }
  set_stars(state);
}

template <typename S>
void starcal_batch(benchmark::State& state) {
  const Table<S>& t = active_table<S>();
  const Inputs<S>& in = inputs<S>();
  std::vector<Result<S>> out(kBatch);
  for (auto _ : state) {
    const std::size_t n = flight::correct_batch(t, in.x.data(), in.y.data(), kBatch, out.data());
    benchmark::DoNotOptimize(n);
    benchmark::DoNotOptimize(out.data());
    benchmark::ClobberMemory();
  }
  set_stars(state);
}

template <typename S>
void starcal_frame(benchmark::State& state) {
  const Table<S>& t = active_table<S>();
  const Inputs<S>& in = inputs<S>();
  const auto frame = std::make_unique<flight::StarFrame<S, kBatch>>();
  for (auto _ : state) {
    const std::size_t n = flight::correct_frame(t, in.x.data(), in.y.data(), kBatch, *frame);
    benchmark::DoNotOptimize(n);
    benchmark::DoNotOptimize(frame->vx);
    benchmark::ClobberMemory();
  }
  set_stars(state);
  // Share of the stars that pass 1 left to the exact path (pass 2).
  int redo = 0;
  for (int k = 0; k < kBatch; ++k) {
    const auto i = static_cast<std::size_t>(k);
    typename Table<S>::Px px{}, py{};
    if constexpr (std::is_same_v<S, flight::FixedPx>) {
      px = in.x[i].raw();
      py = in.y[i].raw();
    } else {
      px = in.x[i];
      py = in.y[i];
    }
    const bool on = px >= t.det_lo_x && px < t.det_hi_x && py >= t.det_lo_y && py < t.det_hi_y;
    const auto e = on ? flight::detail::grid_entry(t, px, py) : Table<S>::kGridSlow;
    redo += (flight::detail::grid_cell(t, e, px, py) == Table<S>::kGridSlow) ? 1 : 0;
  }
  state.counters["exact_path_share"] = static_cast<double>(redo) / kBatch;
}

template <typename S>
void starcal_load(benchmark::State& state, int what) {
  const auto& b = table_bytes<S>();
  auto store = std::make_unique<Store<S>>();
  for (auto _ : state) {
    if (what != 2 || !store->has_active()) {
      if (store->load_and_activate(b.data(), b.size()) != common::TableStatus::kOk)
        state.SkipWithError("load failed");
    }
    if (what != 1) {
      if (store->verify() != common::TableStatus::kOk) state.SkipWithError("verify failed");
    }
  }
  state.counters["bytes"] = static_cast<double>(b.size());
}

}  // namespace

// Tables for every kind, and the flight runtime's accuracy on the validation
// set; also checks that the runtime, the ground reference and the naive
// baseline agree (a benchmark of a wrong answer measures nothing).
namespace {
// Until ground/table/table_writer.cpp lands: the same packing through common/'s
// encoder directly (STARCAL_HAVE_PACK_TABLE is set by perf.cmake when it exists).
[[maybe_unused]] std::vector<std::uint8_t> pack_direct(const ground::CalibrationModel& m, common::ScalarKind kind) {
  common::TableSource s;
  s.detector_width = static_cast<std::uint16_t>(m.detector_width_px);
  s.detector_height = static_cast<std::uint16_t>(m.detector_height_px);
  s.nx = static_cast<std::uint16_t>(m.mesh.nx);
  s.ny = static_cast<std::uint16_t>(m.mesh.ny);
  s.centre_x = m.polynomial.centre_x;
  s.centre_y = m.polynomial.centre_y;
  s.inv_scale = m.polynomial.inv_scale;
  s.rx = m.polynomial.rx.data();
  s.ry = m.polynomial.ry.data();
  s.f = m.intrinsics.f_px;
  s.x0 = m.intrinsics.x0_px;
  s.y0 = m.intrinsics.y0_px;
  common::fit_index_guess(m.mesh.node_x.data(), m.mesh.node_y.data(), static_cast<std::size_t>(m.mesh.nx),
                          static_cast<std::size_t>(m.mesh.ny), s.guess);
  s.inv_cell = m.mesh.inv_cell_size;
  s.node_x = m.mesh.node_x.data();
  s.node_y = m.mesh.node_y.data();
  std::vector<double> gx, gy;
  for (std::size_t c = 0; c < m.mesh.gx.size(); ++c)
    for (int k = 0; k < 4; ++k) {
      gx.push_back(m.mesh.gx[c][static_cast<std::size_t>(k)]);
      gy.push_back(m.mesh.gy[c][static_cast<std::size_t>(k)]);
    }
  s.gx = gx.data();
  s.gy = gy.data();
  s.cell_flags = m.mesh.cell_flags.data();
  s.lookup_steps = 3;
  std::vector<std::uint8_t> out(common::encoded_table_size(kind, s.nx, s.ny));
  std::size_t written = 0;
  const common::EncodeError e = common::encode_table(s, kind, out.data(), out.size(), written);
  if (e != common::EncodeError::kNone)
    throw std::runtime_error(std::string("bench: cannot encode table: ") + common::encode_error_name(e));
  out.resize(written);
  return out;
}

std::vector<std::uint8_t> pack(const ground::CalibrationModel& m, common::ScalarKind kind) {
#ifdef STARCAL_HAVE_PACK_TABLE
  return ground::pack_table(m, kind);
#else
  return pack_direct(m, kind);
#endif
}
}  // namespace

void fill_flight_parts(BenchData& d) {
  d.tables[0] = pack(d.model, common::ScalarKind::kF64);
  d.tables[1] = pack(d.model, common::ScalarKind::kF32);
  d.tables[2] = pack(d.model, common::ScalarKind::kFixed);
}

void check_and_measure_flight(BenchData& d) {
  auto flight_vector = [&](auto tag, double x, double y) {
    using S = decltype(tag);
    const Result<S> r = flight::correct_star(active_table<S>(), to_scalar<S>(x), to_scalar<S>(y));
    return Eigen::Vector3d(to_real(r.v.x), to_real(r.v.y), to_real(r.v.z));
  };
  const char* names[3] = {"starcal_f64", "starcal_f32", "starcal_fixed"};
  for (int k = 0; k < 3; ++k) {
    const Accuracy a = validation_accuracy(d, [&](double x, double y) {
      return k == 0 ? flight_vector(double{}, x, y) : k == 1 ? flight_vector(float{}, x, y)
                                                             : flight_vector(flight::FixedPx{}, x, y);
    });
    d.accuracy[names[k]] = {{"x_3sigma_arcsec", a.x_3sigma_arcsec}, {"y_3sigma_arcsec", a.y_3sigma_arcsec},
                            {"points", a.points}};
  }
  // Agreement over the benchmark's stars (max angle between vectors, arcsec).
  double naive_max = 0.0, f32_max = 0.0, fixed_max = 0.0, frame_max = 0.0;
  auto angle = [](const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
    return std::atan2(a.cross(b).norm(), a.dot(b)) * ground::kArcsecPerRad;
  };
  const auto fo = std::make_unique<flight::StarFrame<float, kBatch>>();
  flight::correct_frame(active_table<float>(), inputs<float>().x.data(), inputs<float>().y.data(), kBatch, *fo);
  int naive_cell_mismatch = 0;
  for (int k = 0; k < kBatch; ++k) {
    const auto i = static_cast<std::size_t>(k);
    const double x = d.star_x[i], y = d.star_y[i];
    const Eigen::Vector3d ref = flight_vector(double{}, x, y);
    const NaiveVector nv = naive_correct(d.model, x, y);
    const Result<double> r = flight::correct_star(active_table<double>(), x, y);
    if (!(r.status & common::kStarExtrapolated)) {
      naive_max = std::max(naive_max, angle(ref, Eigen::Vector3d(nv.v[0], nv.v[1], nv.v[2])));
    } else {
      ++naive_cell_mismatch;  // rim stars: the naive rim rule differs by design
    }
    f32_max = std::max(f32_max, angle(ref, flight_vector(float{}, x, y)));
    fixed_max = std::max(fixed_max, angle(ref, flight_vector(flight::FixedPx{}, x, y)));
    frame_max = std::max(frame_max, angle(ref, Eigen::Vector3d(fo->vx[i], fo->vy[i], fo->vz[i])));
  }
  d.accuracy["agreement_max_arcsec_vs_flight_f64"] = {
      {"naive_inside_mesh", naive_max}, {"flight_f32", f32_max}, {"flight_fixed", fixed_max},
      {"flight_frame_f32", frame_max}, {"rim_stars_excluded_for_naive", naive_cell_mismatch}};
  if (naive_max > 1e-6) throw std::runtime_error("bench: naive baseline disagrees with the flight runtime");
}

}  // namespace starcal::bench

using namespace starcal::bench;
using starcal::flight::FixedPx;
BENCHMARK(starcal_call<double>)->Name("starcal/call/f64");
BENCHMARK(starcal_call<float>)->Name("starcal/call/f32");
BENCHMARK(starcal_call<FixedPx>)->Name("starcal/call/fixed");
BENCHMARK(starcal_call_exact<double>)->Name("starcal/call_exact/f64");
BENCHMARK(starcal_call_exact<float>)->Name("starcal/call_exact/f32");
BENCHMARK(starcal_call_exact<FixedPx>)->Name("starcal/call_exact/fixed");
BENCHMARK(starcal_call_thermal<double>)->Name("starcal/call_thermal/f64");
BENCHMARK(starcal_call_thermal<float>)->Name("starcal/call_thermal/f32");
BENCHMARK(starcal_call_thermal<FixedPx>)->Name("starcal/call_thermal/fixed");
BENCHMARK(starcal_latency<double>)->Name("starcal/latency/f64");
BENCHMARK(starcal_latency<float>)->Name("starcal/latency/f32");
BENCHMARK(starcal_latency<FixedPx>)->Name("starcal/latency/fixed");
BENCHMARK(starcal_batch<double>)->Name("starcal/batch/f64");
BENCHMARK(starcal_batch<float>)->Name("starcal/batch/f32");
BENCHMARK(starcal_batch<FixedPx>)->Name("starcal/batch/fixed");
BENCHMARK(starcal_frame<double>)->Name("starcal/frame/f64");
BENCHMARK(starcal_frame<float>)->Name("starcal/frame/f32");
BENCHMARK(starcal_frame<FixedPx>)->Name("starcal/frame/fixed");
namespace {
void load_verify_f64(benchmark::State& s) { starcal_load<double>(s, 0); }
void load_verify_f32(benchmark::State& s) { starcal_load<float>(s, 0); }
void load_verify_fixed(benchmark::State& s) { starcal_load<FixedPx>(s, 0); }
void load_f64(benchmark::State& s) { starcal_load<double>(s, 1); }
void verify_f64(benchmark::State& s) { starcal_load<double>(s, 2); }
}  // namespace
BENCHMARK(load_verify_f64)->Name("starcal/load_verify/f64");
BENCHMARK(load_verify_f32)->Name("starcal/load_verify/f32");
BENCHMARK(load_verify_fixed)->Name("starcal/load_verify/fixed");
BENCHMARK(load_f64)->Name("starcal/load/f64");
BENCHMARK(verify_f64)->Name("starcal/verify/f64");
