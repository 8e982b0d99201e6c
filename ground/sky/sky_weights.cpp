// The weighted and unweighted sky test on one table (see sky_weights.hpp).
#include "starcal/ground/sky/sky_weights.hpp"

#include <memory>
#include <stdexcept>
#include <string>
#include <type_traits>

#include "starcal/flight/fixed_convert.hpp"
#include "starcal/flight/runtime.hpp"

namespace starcal::ground {

namespace {

constexpr std::size_t kCap = 32;  // the sky pipeline's table capacity (the paper's mesh is 10 × 10)

/// The zone table through the flight runtime: its star vector (stars off the
/// detector, non-finite or without a table are dropped, as in the sky
/// pipeline) and the σ it returns with each star.
template <typename Scalar>
void flight_models(const std::vector<std::uint8_t>& bytes, std::vector<SkyModel>& models) {
  using Store = flight::TableStore<Scalar, kCap, kCap>;
  auto store = std::make_shared<Store>();
  const auto st = store->load_and_activate(bytes.data(), bytes.size());
  if (st != common::TableStatus::kOk) {
    throw std::runtime_error(std::string("sky: the flight runtime refused the weighted zone table: ") +
                             common::table_status_name(st));
  }
  const auto correct = [store](double x, double y) {
    const auto* t = store->active_unguarded();
    if constexpr (std::is_floating_point_v<Scalar>) {
      return flight::correct_star_weighted(*t, flight::centroid_from_double<Scalar>(x),
                                           flight::centroid_from_double<Scalar>(y));
    } else {
      return flight::correct_star_weighted(*t, flight::fixed_from_double<16>(x), flight::fixed_from_double<16>(y));
    }
  };
  const StarVectorFn vector = [correct](double x, double y, Eigen::Vector3d& l) {
    const auto w = correct(x, y);
    if constexpr (std::is_floating_point_v<Scalar>) {
      l = Eigen::Vector3d(static_cast<double>(w.star.v.x), static_cast<double>(w.star.v.y), static_cast<double>(w.star.v.z));
    } else {
      l = Eigen::Vector3d(flight::to_double(w.star.v.x), flight::to_double(w.star.v.y), flight::to_double(w.star.v.z));
      l.normalize();
    }
    return (w.star.status & (common::kStarOffDetector | common::kStarNonFinite | common::kStarNoTable)) == 0u;
  };
  const StarSigmaFn sigma = [correct](double x, double y, double& sx, double& sy) {
    const auto w = correct(x, y);
    const double unit = flight::SigmaRepr<Scalar>::kFixed ? 1.0 / 65536.0 : 1.0;  // Q16 arcsec in fixed point
    sx = static_cast<double>(w.sigma_x) * unit;
    sy = static_cast<double>(w.sigma_y) * unit;
    return w.has_sigma;
  };
  models.push_back({"zone", vector, {}});
  models.push_back({"zone_weighted", vector, sigma});
}

}  // namespace

SkyWeightsResult run_sky_weights(const SkyPipelineResult& r) {
  SkyWeightsResult w;
  const auto zone = r.tables.find("sky_zone.bin");
  if (zone == r.tables.end()) throw std::logic_error("sky: the pipeline wrote no zone table");
  std::vector<std::size_t> vlines(r.sim.validation.size());
  for (std::size_t i = 0; i < vlines.size(); ++i) vlines[i] = i + 3;  // as in the CSV: comment, header, rows
  const std::vector<TurntablePoint> validation = group_points(r.sim.validation, vlines);
  w.table = zone->second;
  w.sigma = estimate_star_sigma(r.fit.model, w.table, r.fit.campaign, r.sim.campaign, validation,
                                "simulated validation set (" + r.options.preset + ")");
  append_star_sigma(w.table, w.sigma, "sky_zone.bin");
  std::vector<SkyModel> models;
  switch (r.options.scalar) {
    case common::ScalarKind::kF64: flight_models<double>(w.table, models); break;
    case common::ScalarKind::kF32: flight_models<float>(w.table, models); break;
    case common::ScalarKind::kFixed: flight_models<flight::FixedPx>(w.table, models); break;
  }
  w.sky = run_sky_test(r.sim.sensor, models, r.options.sky);
  return w;
}

nlohmann::json sky_weights_json(const SkyWeightsResult& w) {
  const auto series = [](const SkyModelSeries& s) {
    return nlohmann::json{{"total_x_3sigma_arcsec", s.total_x_3sigma_arcsec},
                          {"total_y_3sigma_arcsec", s.total_y_3sigma_arcsec},
                          {"total_x_max_arcsec", s.total_x_max_arcsec},
                          {"total_y_max_arcsec", s.total_y_max_arcsec},
                          {"lsfe_x_arcsec", s.lsfe_x_arcsec},
                          {"lsfe_y_arcsec", s.lsfe_y_arcsec}};
  };
  const auto ratio = [](double a, double b) { return b > 0.0 ? a / b : 0.0; };
  const SkyModelSeries &u = w.unweighted(), &v = w.weighted();
  nlohmann::json sigma = star_sigma_json(w.sigma);
  sigma.erase("cells");
  return {{"model", "zone"},
          {"frames_solved", w.sky.frames_solved},
          {"unweighted", series(u)},
          {"weighted", series(v)},
          {"ratio_total_x", ratio(v.total_x_3sigma_arcsec, u.total_x_3sigma_arcsec)},
          {"ratio_total_y", ratio(v.total_y_3sigma_arcsec, u.total_y_3sigma_arcsec)},
          {"sigma", sigma}};
}

}  // namespace starcal::ground
