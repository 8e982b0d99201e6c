// The sky test end to end (see sky_pipeline.hpp).
#include "starcal/ground/sky/sky_pipeline.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>
#include <stdexcept>

#include "starcal/flight/runtime.hpp"
#include "starcal/flight/fixed_convert.hpp"
#include "starcal/ground/io/atomic_file.hpp"
#include "starcal/ground/fit/evaluation.hpp"
#include "starcal/ground/core/geometry.hpp"
#include "starcal/ground/models/neural_net.hpp"
#include "starcal/ground/table/table_writer.hpp"

namespace starcal::ground {
namespace {

// Capacity of the flight tables the sky test loads (the paper's mesh is 10 × 10).
constexpr std::size_t kSkyMaxNx = 32;
constexpr std::size_t kSkyMaxNy = 32;

const char* scalar_name(common::ScalarKind k) {
  switch (k) {
    case common::ScalarKind::kF64: return "f64";
    case common::ScalarKind::kF32: return "f32";
    case common::ScalarKind::kFixed: return "fixed";
  }
  return "?";
}

// A star is usable unless the runtime says it is off the detector, non-finite
// or there is no table (extrapolated and flagged-cell answers are defined).
bool usable(common::StarStatus st) {
  return (st & (common::kStarOffDetector | common::kStarNonFinite | common::kStarNoTable)) == 0u;
}

template <typename Scalar>
StarVectorFn flight_star_vector(const std::vector<std::uint8_t>& bytes, const std::string& what) {
  using Store = flight::TableStore<Scalar, kSkyMaxNx, kSkyMaxNy>;
  auto store = std::make_shared<Store>();
  const auto st = store->load_and_activate(bytes.data(), bytes.size());
  if (st != common::TableStatus::kOk)
    throw std::runtime_error("sky: the flight runtime refused the " + what + " table (status " +
                             std::to_string(static_cast<int>(st)) + ")");
  return [store](double x, double y, Eigen::Vector3d& L) {
    const auto* t = store->active_unguarded();
    if constexpr (std::is_floating_point_v<Scalar>) {
      const auto r = flight::correct_star(*t, flight::centroid_from_double<Scalar>(x), flight::centroid_from_double<Scalar>(y));
      L = Eigen::Vector3d(static_cast<double>(r.v.x), static_cast<double>(r.v.y), static_cast<double>(r.v.z));
      return usable(r.status);
    } else {
      const auto r = flight::correct_star(*t, flight::fixed_from_double<16>(x), flight::fixed_from_double<16>(y));
      L = Eigen::Vector3d(flight::to_double(r.v.x), flight::to_double(r.v.y), flight::to_double(r.v.z));
      L.normalize();
      return usable(r.status);
    }
  };
}

StarVectorFn flight_model(const CalibrationModel& model, common::ScalarKind kind, const std::string& what,
                          std::map<std::string, std::vector<std::uint8_t>>& tables) {
  const std::vector<std::uint8_t>& bytes = tables["sky_" + what + ".bin"] = pack_table(model, kind);
  switch (kind) {
    case common::ScalarKind::kF64: return flight_star_vector<double>(bytes, what);
    case common::ScalarKind::kF32: return flight_star_vector<float>(bytes, what);
    case common::ScalarKind::kFixed: return flight_star_vector<flight::FixedPx>(bytes, what);
  }
  throw std::invalid_argument("sky: unknown scalar kind");
}

StarVectorFn ground_model(const DistortionModel& m, const Intrinsics& in) {
  return [&m, in](double x, double y, Eigen::Vector3d& L) {
    const Eigen::Vector2d d = m.correction(x, y);
    L = star_vector(in, x + d.x(), y + d.y());
    return true;
  };
}

}  // namespace

const SkyMethodSummary* SkyPipelineResult::method(std::string_view name) const {
  for (const auto& m : methods)
    if (m.name == name) return &m;
  return nullptr;
}

namespace {

/// Step 1: the calibration campaign of the same sensor, simulated and
/// fitted in-process (into r.sim and r.fit).
void simulate_and_fit(const SkyPipelineOptions& opt, const SensorModel& sensor, SkyPipelineResult& r) {
  SimulationConfig cfg = preset_config(opt.preset);
  cfg.seed = opt.campaign_seed;
  cfg.validation_points = opt.validation_points;
  r.sim = simulate(sensor, cfg);
  std::vector<std::size_t> lines(r.sim.campaign.size());
  for (std::size_t i = 0; i < lines.size(); ++i) lines[i] = i + 3;  // as in the CSV: comment, header, rows
  const Campaign campaign = build_campaign(r.sim.campaign, lines, "simulated campaign (" + opt.preset + ")");
  std::vector<std::size_t> vlines(r.sim.validation.size());
  for (std::size_t i = 0; i < vlines.size(); ++i) vlines[i] = i + 3;
  const std::vector<TurntablePoint> validation = group_points(r.sim.validation, vlines);
  FitOptions fo;
  fo.detector_width_px = sensor.width_px;
  fo.detector_height_px = sensor.height_px;
  fo.stars = static_cast<int>(std::lround(opt.sky.mean_stars));
  r.fit = fit_calibration(campaign, &validation, fo);
}

/// Step 2: one star-vector function per fitted model (the table models
/// through the flight runtime, the others on the ground), and each model's
/// summary with its calibration validation figure (into r.methods).
std::vector<SkyModel> star_vector_models(const SkyPipelineOptions& opt, SkyPipelineResult& r) {
  const Intrinsics& in = r.fit.interior.intrinsics;
  std::vector<SkyModel> models;
  for (std::size_t k = 0; k < r.fit.methods.size(); ++k) {
    const std::string& name = r.fit.methods[k].name;
    SkyMethodSummary s;
    s.name = name;
    if (name == "zone") {
      models.push_back({name, flight_model(r.fit.model, opt.scalar, name, r.tables)});
      s.applied_by = std::string("flight runtime (") + scalar_name(opt.scalar) + ")";
    } else if (name == "polynomial") {
      // The polynomial alone is the zone table with every cell term zero.
      CalibrationModel poly = r.fit.model;
      for (auto& g : poly.mesh.gx) g = {0.0, 0.0, 0.0, 0.0};
      for (auto& g : poly.mesh.gy) g = {0.0, 0.0, 0.0, 0.0};
      models.push_back({name, flight_model(poly, opt.scalar, name, r.tables)});
      s.applied_by = std::string("flight runtime (") + scalar_name(opt.scalar) + ", cell terms zero)";
    } else {
      const DistortionModel* m = r.fit.fitted(name);
      if (m == nullptr) throw std::logic_error("sky: the fit has no model '" + name + "'");
      models.push_back({name, ground_model(*m, in)});
      s.applied_by = "ground correction";
    }
    s.validation_x_3sigma_arcsec = r.fit.methods[k].validation.x_3sigma_arcsec;
    s.validation_y_3sigma_arcsec = r.fit.methods[k].validation.y_3sigma_arcsec;
    s.validation_x_max_arcsec = r.fit.methods[k].validation.x_max_arcsec;
    s.validation_y_max_arcsec = r.fit.methods[k].validation.y_max_arcsec;
    r.methods.push_back(s);
  }
  return models;
}

/// Error budget of each validation figure from the truth (see
/// SkyMethodSummary): the same validation points without centroid noise,
/// and without noise and S-curve (frozen).
void add_error_budget(const SensorModel& sensor, SkyPipelineResult& r) {
  const Intrinsics& in = r.fit.interior.intrinsics;
  std::vector<EvalPoint> no_noise, frozen;
  for (std::size_t i = 0; i < r.sim.validation.size(); ++i) {
    const auto& row = r.sim.validation[i];
    const Eigen::Vector3d& w = r.sim.validation_true_direction[i];
    const Eigen::Vector2d a = project(sensor, w, true), b = project(sensor, w, false);
    no_noise.push_back({row.azimuth_deg, row.elevation_deg, a.x(), a.y()});
    frozen.push_back({row.azimuth_deg, row.elevation_deg, b.x(), b.y()});
  }
  for (auto& s : r.methods) {
    const DistortionModel* m = r.fit.fitted(s.name);
    const auto e1 = three_sigma(angle_errors(*m, in, r.fit.interior.alignment, no_noise));
    const auto e2 = three_sigma(angle_errors(*m, in, r.fit.interior.alignment, frozen));
    s.no_noise_x_3sigma_arcsec = e1.x_3sigma_arcsec;
    s.no_noise_y_3sigma_arcsec = e1.y_3sigma_arcsec;
    s.frozen_x_3sigma_arcsec = e2.x_3sigma_arcsec;
    s.frozen_y_3sigma_arcsec = e2.y_3sigma_arcsec;
  }
}

/// Step 3 (after the sky test): each model's low-frequency error estimated
/// from its calibration figure (validation / sqrt(stars per frame)) beside
/// the one the sky test measured.
void compare_with_sky(SkyPipelineResult& r) {
  const double sqrt_n = std::sqrt(r.sky.mean_stars_per_frame);
  for (std::size_t k = 0; k < r.methods.size(); ++k) {
    auto& s = r.methods[k];
    const auto& m = r.sky.models[k];
    s.estimated_lsfe_x_arcsec = s.validation_x_3sigma_arcsec / sqrt_n;
    s.estimated_lsfe_y_arcsec = s.validation_y_3sigma_arcsec / sqrt_n;
    s.simulated_lsfe_x_arcsec = m.lsfe_x_arcsec;
    s.simulated_lsfe_y_arcsec = m.lsfe_y_arcsec;
    s.ratio_x = s.estimated_lsfe_x_arcsec > 0 ? s.simulated_lsfe_x_arcsec / s.estimated_lsfe_x_arcsec : 0.0;
    s.ratio_y = s.estimated_lsfe_y_arcsec > 0 ? s.simulated_lsfe_y_arcsec / s.estimated_lsfe_y_arcsec : 0.0;
    s.total_x_3sigma_arcsec = m.total_x_3sigma_arcsec;
    s.total_y_3sigma_arcsec = m.total_y_3sigma_arcsec;
    s.total_x_max_arcsec = m.total_x_max_arcsec;
    s.total_y_max_arcsec = m.total_y_max_arcsec;
    s.stars_dropped = m.stars_dropped;
  }
}

}  // namespace

SkyPipelineResult run_sky_pipeline(const SkyPipelineOptions& opt) {
  SkyPipelineResult r;
  r.options = opt;
  const auto t0 = std::chrono::steady_clock::now();
  const SensorModel sensor = preset_sensor(opt.preset);
  simulate_and_fit(opt, sensor, r);
  const auto t1 = std::chrono::steady_clock::now();
  const std::vector<SkyModel> models = star_vector_models(opt, r);
  add_error_budget(sensor, r);
  r.sky = run_sky_test(sensor, models, opt.sky);
  const auto t2 = std::chrono::steady_clock::now();
  compare_with_sky(r);
  r.seconds_simulate_fit = std::chrono::duration<double>(t1 - t0).count();
  r.seconds_sky = std::chrono::duration<double>(t2 - t1).count();
  return r;
}

nlohmann::json sky_report_json(const SkyPipelineResult& r) {
  const auto& o = r.options;
  nlohmann::json j;
  j["sky_test"] = {
      {"preset", o.preset},
      {"campaign_seed", o.campaign_seed},
      {"sky_seed", o.sky.seed},
      {"frames", o.sky.frames},
      {"period_s", o.sky.period_s},
      {"duration_s", o.sky.frames * o.sky.period_s},
      {"requested_mean_stars", o.sky.mean_stars},
      {"limiting_magnitude", r.sky.limiting_magnitude},
      {"catalogue_stars", r.sky.catalogue_stars},
      {"distinct_stars_seen", r.sky.distinct_stars},
      {"mean_stars_per_frame", r.sky.mean_stars_per_frame},
      {"min_stars_per_frame", r.sky.min_stars_per_frame},
      {"max_stars_per_frame", r.sky.max_stars_per_frame},
      {"frames_solved", r.sky.frames_solved},
      {"frames_skipped", r.sky.frames_skipped},
      {"drift_rate_deg_per_s", o.sky.drift_rate_deg_per_s},
      {"drift_total_deg", o.sky.drift_rate_deg_per_s * o.sky.frames * o.sky.period_s},
      {"drift_axis_deg", o.sky.drift_axis_deg},
      {"trend", {{"kind", "centred moving average"}, {"window_s", o.sky.trend_window_s}}},
      {"magnitude_noise", o.sky.magnitude_noise},
      {"attitude_solver", "SVD (Wahba), equal weights"},
      {"table_scalar", scalar_name(o.scalar)},
  };
  j["calibration"] = {{"validation_kind", r.fit.validation_kind},
                      {"validation_points", r.fit.validation_points.size()},
                      {"intrinsics", {{"f_px", r.fit.interior.intrinsics.f_px},
                                      {"x0_px", r.fit.interior.intrinsics.x0_px},
                                      {"y0_px", r.fit.interior.intrinsics.y0_px}}}};
  nlohmann::json methods = nlohmann::json::object();
  for (const auto& s : r.methods) {
    methods[s.name] = {{"applied_by", s.applied_by},
                       {"validation_x_3sigma_arcsec", s.validation_x_3sigma_arcsec},
                       {"validation_y_3sigma_arcsec", s.validation_y_3sigma_arcsec},
                       {"validation_x_max_arcsec", s.validation_x_max_arcsec},
                       {"validation_y_max_arcsec", s.validation_y_max_arcsec},
                       {"estimated_lsfe_x_arcsec", s.estimated_lsfe_x_arcsec},
                       {"estimated_lsfe_y_arcsec", s.estimated_lsfe_y_arcsec},
                       {"simulated_lsfe_x_arcsec", s.simulated_lsfe_x_arcsec},
                       {"simulated_lsfe_y_arcsec", s.simulated_lsfe_y_arcsec},
                       {"simulated_over_estimated_x", s.ratio_x},
                       {"simulated_over_estimated_y", s.ratio_y},
                       {"total_error_x_3sigma_arcsec", s.total_x_3sigma_arcsec},
                       {"total_error_y_3sigma_arcsec", s.total_y_3sigma_arcsec},
                       {"total_error_x_max_arcsec", s.total_x_max_arcsec},
                       {"total_error_y_max_arcsec", s.total_y_max_arcsec},
                       {"stars_dropped", s.stars_dropped},
                       {"error_budget",
                        {{"validation_without_noise_x_3sigma_arcsec", s.no_noise_x_3sigma_arcsec},
                         {"validation_without_noise_y_3sigma_arcsec", s.no_noise_y_3sigma_arcsec},
                         {"frozen_model_error_x_3sigma_arcsec", s.frozen_x_3sigma_arcsec},
                         {"frozen_model_error_y_3sigma_arcsec", s.frozen_y_3sigma_arcsec},
                         {"frozen_over_validation_x",
                          s.validation_x_3sigma_arcsec > 0 ? s.frozen_x_3sigma_arcsec / s.validation_x_3sigma_arcsec : 0.0},
                         {"frozen_over_validation_y",
                          s.validation_y_3sigma_arcsec > 0 ? s.frozen_y_3sigma_arcsec / s.validation_y_3sigma_arcsec : 0.0}}}};
  }
  j["methods"] = methods;
  const double px_arcsec = kArcsecPerRad / r.fit.interior.intrinsics.f_px;
  const auto& d = r.sim.sensor.distortion;
  j["error_budget_model"] = {
      {"arcsec_per_px", px_arcsec},
      {"frame_noise_px", d.noise_px},
      {"validation_frames", r.sim.config.frames},
      {"validation_noise_3sigma_arcsec", 3.0 * d.noise_px / std::sqrt(static_cast<double>(r.sim.config.frames)) * px_arcsec},
      {"scurve_x_3sigma_arcsec", 3.0 * d.scurve_x_px / std::sqrt(2.0) * px_arcsec},
      {"scurve_y_3sigma_arcsec", 3.0 * d.scurve_y_px / std::sqrt(2.0) * px_arcsec},
      {"sky_frame_noise_3sigma_arcsec_per_star", 3.0 * d.noise_px * px_arcsec},
      {"sky_trend_noise_3sigma_arcsec",
       3.0 * d.noise_px * px_arcsec /
           std::sqrt(std::max(1.0, r.sky.mean_stars_per_frame * r.options.sky.trend_window_s / r.options.sky.period_s))}};
  j["runtime_s"] = {{"simulate_and_fit", r.seconds_simulate_fit}, {"sky", r.seconds_sky}};
  return j;
}

}  // namespace starcal::ground
