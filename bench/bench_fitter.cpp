// The fitter end to end on a 30 x 30-node campaign with 50 frames per node
// (45 000 rows): CSV text → campaign (robust averaging) → core LM → residual
// field → radial, polynomial, zone → evaluation on a 200-point validation set,
// boundary jump (the target: < 2 s). A second case uses cross-validation
// instead of a validation set. Then, per lattice size, a fit with and
// without a validation set and their ratio.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <ctime>
#include <map>
#include <stdexcept>
#include <string>

#include "starcal/ground/fit/calibration_fit.hpp"
#include "starcal/ground/models/neural_net.hpp"
#include "starcal/ground/sim/simulator.hpp"

namespace {

using namespace starcal::ground;

// The first two cases time radial, polynomial and zone (what they always
// timed); the lattice cases below time every model, the neural net too.
FitOptions paper_models() {
  FitOptions o;
  o.methods = {"radial"};
  return o;
}

struct BenchData {
  std::string campaign_csv;
  std::vector<TurntablePoint> validation;
};

const BenchData& data() {
  static const BenchData d = [] {
    SimulationConfig cfg = preset_config("paper");
    cfg.lattice = 30;
    cfg.frames = 50;
    cfg.validation_points = 200;
    const SimulatedCampaign sim = simulate(preset_sensor("paper"), cfg);
    BenchData out;
    out.campaign_csv = rows_to_csv(sim.campaign, "bench: 30 x 30 nodes, 50 frames each");
    for (const auto& r : sim.validation) out.validation.push_back({r.azimuth_deg, r.elevation_deg, r.x_px, r.y_px, 1, 0});
    return out;
  }();
  return d;
}

void BM_FitCampaign30x30(benchmark::State& state) {
  const BenchData& d = data();
  for (auto _ : state) {
    const Campaign c = parse_campaign_csv_text(d.campaign_csv, "bench.csv");
    const CalibrationFit fit = fit_calibration(c, &d.validation, paper_models());
    benchmark::DoNotOptimize(fit.methods.back().validation.x_3sigma_arcsec);
  }
  state.counters["rows"] = 45000;
}
BENCHMARK(BM_FitCampaign30x30)->Unit(benchmark::kMillisecond)->MinTime(2.0);

void BM_FitCampaign30x30CrossValidation(benchmark::State& state) {
  const BenchData& d = data();
  for (auto _ : state) {
    const Campaign c = parse_campaign_csv_text(d.campaign_csv, "bench.csv");
    const CalibrationFit fit = fit_calibration(c, nullptr, paper_models());
    benchmark::DoNotOptimize(fit.methods.back().validation.x_3sigma_arcsec);
  }
}
BENCHMARK(BM_FitCampaign30x30CrossValidation)->Unit(benchmark::kMillisecond)->Iterations(2);

// The cost of a fit without a validation set against one with it, on N x N
// lattices of the paper's sensor (20 frames per node, 200 validation points),
// every model (radial, polynomial, zone, neural net). Without a validation
// set every model is cross-validated: leave one node out for polynomial and
// zone (cheap linear fits), 10 folds for radial and the neural net (whose
// fits are iterative), so the cost stays a bounded multiple of the validated
// fit and grows about linearly with the nodes.
struct LatticeData {
  std::string campaign_csv;
  std::vector<TurntablePoint> validation;
};

const LatticeData& lattice_data(int n) {
  static std::map<int, LatticeData> cache;
  auto it = cache.find(n);
  if (it != cache.end()) return it->second;
  SimulationConfig cfg = preset_config("paper");
  cfg.lattice = n;
  cfg.frames = 20;
  cfg.validation_points = 200;
  const SimulatedCampaign sim = simulate(preset_sensor("paper"), cfg);
  LatticeData d;
  d.campaign_csv = rows_to_csv(sim.campaign, "bench lattice");
  for (const auto& r : sim.validation) d.validation.push_back({r.azimuth_deg, r.elevation_deg, r.x_px, r.y_px, 1, 0});
  return cache.emplace(n, std::move(d)).first->second;
}

// Process CPU time (the fit is single-threaded): on a shared machine the
// wall time says more about the other processes than about the fit.
double seconds_of_fit(const LatticeData& d, bool with_validation) {
  const std::clock_t t0 = std::clock();
  const Campaign c = parse_campaign_csv_text(d.campaign_csv, "bench.csv");
  const CalibrationFit fit = fit_calibration(c, with_validation ? &d.validation : nullptr);
  if (fit.method("neural_net") == nullptr) throw std::logic_error("the fit ran without the neural net");
  benchmark::DoNotOptimize(fit.methods.back().validation.x_3sigma_arcsec);
  return static_cast<double>(std::clock() - t0) / CLOCKS_PER_SEC;
}

void BM_FitWithValidationSet(benchmark::State& state) {
  const LatticeData& d = lattice_data(static_cast<int>(state.range(0)));
  for (auto _ : state) benchmark::DoNotOptimize(seconds_of_fit(d, true));
  state.counters["nodes"] = static_cast<double>(state.range(0) * state.range(0));
}
BENCHMARK(BM_FitWithValidationSet)->Arg(20)->Arg(30)->Unit(benchmark::kMillisecond)->Iterations(3);

// x_validated_fit: this fit's CPU time over the fastest of three fits of the
// same campaign with the validation set, measured beside it in the same process.
void BM_FitWithoutValidationSet(benchmark::State& state) {
  const LatticeData& d = lattice_data(static_cast<int>(state.range(0)));
  double validated = 1e300;
  for (int k = 0; k < 3; ++k) validated = std::min(validated, seconds_of_fit(d, true));
  double total = 0.0;
  int runs = 0;
  for (auto _ : state) {
    total += seconds_of_fit(d, false);
    ++runs;
  }
  state.counters["nodes"] = static_cast<double>(state.range(0) * state.range(0));
  state.counters["validated_fit_cpu_ms"] = validated * 1e3;
  state.counters["x_validated_fit"] = total / runs / validated;
}
BENCHMARK(BM_FitWithoutValidationSet)->Arg(20)->Arg(30)->Unit(benchmark::kMillisecond)->Iterations(1);

}  // namespace
