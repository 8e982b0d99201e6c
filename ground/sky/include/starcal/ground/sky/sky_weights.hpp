// What per-star weights gain on the sky test: the zone table of a sky
// pipeline run gets its star weights (fit/star_sigma.hpp: from the
// simulated validation set and the campaign's repeated frames), and the sky
// test is flown again, same sky, same seed, same frames, with two models
// from that one table through the flight runtime: its stars at equal
// weights ("unweighted") and at 1/σ² from the σ the runtime returns with
// each star ("weighted", flight/weighted_corrector.hpp). `starcal sky`
// reports both (star_weights.*, docs/conventions.md).
#pragma once

#include <cstdint>
#include <vector>

#include <nlohmann/json.hpp>

#include "starcal/ground/fit/star_sigma.hpp"
#include "starcal/ground/sky/sky_pipeline.hpp"
#include "starcal/ground/sky/sky_session.hpp"

namespace starcal::ground {

struct SkyWeightsResult {
  StarSigmaEstimate sigma;
  std::vector<std::uint8_t> table;  ///< the zone table with its star-weight block
  SkyTestResult sky;                ///< models[0] unweighted, models[1] weighted
  const SkyModelSeries& unweighted() const { return sky.models[0]; }
  const SkyModelSeries& weighted() const { return sky.models[1]; }
};

/// Runs the weighted and unweighted sky test on r's zone table (r from
/// run_sky_pipeline, whose options it reuses).
SkyWeightsResult run_sky_weights(const SkyPipelineResult& r);

/// The report's star_weights object.
nlohmann::json sky_weights_json(const SkyWeightsResult& w);

}  // namespace starcal::ground
