#include "fixture.hpp"

#include <cmath>
#include <random>
#include <stdexcept>

#include "naive.hpp"
#include "starcal/ground/core/geometry.hpp"
#include "starcal/ground/core/interior_orientation.hpp"
#include "starcal/ground/models/polynomial_model.hpp"
#include "starcal/ground/core/residual_field.hpp"
#include "starcal/ground/models/zone_model.hpp"

namespace starcal::bench {
namespace {

double three_sigma(const std::vector<double>& v) {
  double mean = 0.0;
  for (double e : v) mean += e;
  mean /= static_cast<double>(v.size());
  double ss = 0.0;
  for (double e : v) ss += (e - mean) * (e - mean);
  return 3.0 * std::sqrt(ss / static_cast<double>(v.size() - 1));
}

nlohmann::json to_json(const Accuracy& a) {
  return {{"x_3sigma_arcsec", a.x_3sigma_arcsec}, {"y_3sigma_arcsec", a.y_3sigma_arcsec}, {"points", a.points}};
}

}  // namespace

Accuracy validation_accuracy(const BenchData& d,
                             const std::function<Eigen::Vector3d(double, double)>& vector_of) {
  std::vector<double> ex, ey;
  for (std::size_t k = 0; k < d.validation.size(); ++k) {
    const Eigen::Vector3d lc = vector_of(d.validation[k].x_px, d.validation[k].y_px);
    const Eigen::Vector2d e = ground::angle_error(d.validation_reference[k], lc);
    ex.push_back(e.x() * ground::kArcsecPerRad);
    ey.push_back(e.y() * ground::kArcsecPerRad);
  }
  return {three_sigma(ex), three_sigma(ey), static_cast<int>(ex.size())};
}

void fill_flight_parts(BenchData& d);  // bench_starcal.cpp: tables + flight accuracy

namespace {

BenchData build() {
  BenchData d;
  const ground::SensorModel sensor = ground::preset_sensor("paper");
  const ground::SimulationConfig config = ground::preset_config("paper");
  d.sim = ground::simulate(sensor, config);

  std::vector<std::size_t> lines(d.sim.campaign.size());
  for (std::size_t k = 0; k < lines.size(); ++k) lines[k] = k + 2;
  d.campaign = ground::build_campaign(d.sim.campaign, lines, "simulated");

  // Seed §1.1 on the core nodes.
  const ground::CoreSelection core = ground::select_core(d.campaign, 3.0);
  std::vector<ground::PinholeObservation> obs;
  for (int idx : core.node_indices) {
    const auto& n = d.campaign.nodes[static_cast<std::size_t>(idx)];
    obs.push_back({n.azimuth_deg * ground::kDegToRad, n.elevation_deg * ground::kDegToRad, n.x_px, n.y_px});
  }
  const ground::InteriorOrientationFit io = ground::fit_interior_orientation(obs);
  if (!io.converged) throw std::runtime_error("bench: interior orientation did not converge");

  const ground::ResidualField field = ground::compute_residual_field(d.campaign, io.intrinsics, io.alignment);
  d.model.detector_width_px = sensor.width_px;
  d.model.detector_height_px = sensor.height_px;
  d.model.intrinsics = io.intrinsics;
  d.model.alignment = io.alignment;
  d.model.polynomial = ground::fit_polynomial(field);
  d.model.mesh = ground::build_zone_mesh(field, d.model.polynomial);

  // Validation set and its reference vectors (eq. 9, fitted alignment).
  std::vector<std::size_t> vlines(d.sim.validation.size());
  for (std::size_t k = 0; k < vlines.size(); ++k) vlines[k] = k + 2;
  d.validation = ground::group_points(d.sim.validation, vlines);
  const Eigen::Matrix3d A = ground::alignment_matrix(io.alignment);
  for (const auto& p : d.validation)
    d.validation_reference.push_back(
        (A * ground::turntable_direction(p.azimuth_deg * ground::kDegToRad, p.elevation_deg * ground::kDegToRad))
            .normalized());

  // OpenCV peers, fitted to the same nodes with the same alignment.
  std::vector<Eigen::Vector3d> dirs;
  std::vector<Eigen::Vector2d> cents;
  std::vector<Eigen::Vector2d> nn_in, nn_out;
  for (const auto& n : field.nodes) {
    if (!n.present) continue;
    dirs.push_back(A * ground::turntable_direction(n.azimuth_deg * ground::kDegToRad,
                                                   n.elevation_deg * ground::kDegToRad));
    cents.emplace_back(n.x_px, n.y_px);
    nn_in.emplace_back(n.x_px, n.y_px);
    nn_out.emplace_back(n.dx_px, n.dy_px);
  }
  d.cv5 = fit_opencv_model(dirs, cents, io.intrinsics, 5);
  d.cv14 = fit_opencv_model(dirs, cents, io.intrinsics, 14);

  // Neural-network baseline (seed Table 1), default shape and training.
  d.nn = ground::NeuralNet::train(nn_in, nn_out);

  // Stars: uniform over the detector, rim included.
  std::mt19937_64 rng(20240605);
  std::uniform_real_distribution<double> ux(0.0, sensor.width_px - 1.0), uy(0.0, sensor.height_px - 1.0);
  for (int k = 0; k < kBatch; ++k) {
    d.star_x.push_back(ux(rng));
    d.star_y.push_back(uy(rng));
    d.star_xf.push_back(static_cast<float>(d.star_x.back()));
    d.star_yf.push_back(static_cast<float>(d.star_y.back()));
  }

  // Accuracy of every model on the validation set.
  const ground::Intrinsics in = io.intrinsics;
  auto& acc = d.accuracy;
  acc["opencv_k5"] = to_json(validation_accuracy(d, [&](double x, double y) { return opencv_star_vector(d.cv5, x, y); }));
  acc["opencv_k14"] =
      to_json(validation_accuracy(d, [&](double x, double y) { return opencv_star_vector(d.cv14, x, y); }));
  acc["opencv_k5"]["train_rms_px"] = d.cv5.train_rms_px;
  acc["opencv_k14"]["train_rms_px"] = d.cv14.train_rms_px;
  acc["polynomial_only"] = to_json(validation_accuracy(d, [&](double x, double y) {
    const Eigen::Vector2d c = ground::polynomial_correction(d.model.polynomial, x, y);
    return ground::star_vector(in, x + c.x(), y + c.y());
  }));
  acc["zone_ground_reference"] = to_json(validation_accuracy(d, [&](double x, double y) {
    const ground::ZoneCorrection c = ground::zone_correction(d.model, x, y);
    return ground::star_vector(in, x + c.dx, y + c.dy);
  }));
  acc["naive"] = to_json(validation_accuracy(d, [&](double x, double y) {
    const NaiveVector v = naive_correct(d.model, x, y);
    return Eigen::Vector3d(v.v[0], v.v[1], v.v[2]);
  }));
  acc["neural_net"] = to_json(validation_accuracy(d, [&](double x, double y) {
    double c[2];
    d.nn.correction_raw(x, y, c);
    return ground::star_vector(in, x + c[0], y + c[1]);
  }));
  acc["neural_net"]["shape"] = d.nn.describe();
  acc["validation_set"] = "simulator 'paper' preset validation points (off-grid turntable positions), "
                          "reference vectors from the fitted alignment (seed eq. 9), 3·std in arcsec";
  fill_flight_parts(d);
  return d;
}

}  // namespace

BenchData& bench_data_raw() {
  static BenchData d = build();
  return d;
}

void check_and_measure_flight(BenchData& d);  // bench_starcal.cpp

const BenchData& bench_data() {
  static const bool checked = [] {
    check_and_measure_flight(bench_data_raw());
    return true;
  }();
  (void)checked;
  return bench_data_raw();
}

}  // namespace starcal::bench
