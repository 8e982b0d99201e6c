// One simulated paper campaign (and its faulty twin), fitted once and shared
// by the tests that need it (keeps the ground test binary fast).
#pragma once

#include <vector>

#include "starcal/ground/fit/calibration_fit.hpp"
#include "starcal/ground/sim/simulator.hpp"

namespace starcal::test {

struct PaperCase {
  ground::SimulatedCampaign sim;
  ground::CalibrationFit fit;
};

inline ground::Campaign campaign_from(const ground::SimulatedCampaign& sim) {
  std::vector<std::size_t> lines(sim.campaign.size());
  for (std::size_t k = 0; k < lines.size(); ++k) lines[k] = k + 3;
  return ground::build_campaign(sim.campaign, lines, "simulated.csv");
}

inline PaperCase make_case(const char* preset) {
  PaperCase c;
  c.sim = ground::simulate(ground::preset_sensor(preset), ground::preset_config(preset));
  std::vector<ground::TurntablePoint> val;
  for (const auto& r : c.sim.validation) val.push_back({r.azimuth_deg, r.elevation_deg, r.x_px, r.y_px, 1, 0});
  c.fit = ground::fit_calibration(campaign_from(c.sim), &val);
  return c;
}

inline const PaperCase& paper_case() {
  static const PaperCase c = make_case("paper");
  return c;
}

inline const PaperCase& faults_case() {
  static const PaperCase c = make_case("faults");
  return c;
}

}  // namespace starcal::test
