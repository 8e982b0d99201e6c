// The fitter end to end on a 30 x 30-node campaign with 50 frames per node
// (45 000 rows): CSV text → campaign (robust averaging) → core LM → residual
// field → radial, polynomial, zone → evaluation on a 200-point validation set,
// boundary jump. Issue 2 requires < 2 s. A second case uses leave-one-node-out
// cross-validation instead of a validation set (900 refits of every model).
#include <benchmark/benchmark.h>

#include <string>

#include "starcal/ground/fit/calibration_fit.hpp"
#include "starcal/ground/sim/simulator.hpp"

namespace {

using namespace starcal::ground;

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
    const CalibrationFit fit = fit_calibration(c, &d.validation);
    benchmark::DoNotOptimize(fit.methods.back().validation.x_3sigma_arcsec);
  }
  state.counters["rows"] = 45000;
}
BENCHMARK(BM_FitCampaign30x30)->Unit(benchmark::kMillisecond)->MinTime(2.0);

void BM_FitCampaign30x30CrossValidation(benchmark::State& state) {
  const BenchData& d = data();
  for (auto _ : state) {
    const Campaign c = parse_campaign_csv_text(d.campaign_csv, "bench.csv");
    const CalibrationFit fit = fit_calibration(c, nullptr);
    benchmark::DoNotOptimize(fit.methods.back().validation.x_3sigma_arcsec);
  }
}
BENCHMARK(BM_FitCampaign30x30CrossValidation)->Unit(benchmark::kMillisecond)->Iterations(2);

}  // namespace
