#include "starcal/ground/fit/thermal_fit.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include <Eigen/Dense>

#include "starcal/ground/core/geometry.hpp"
#include "starcal/ground/models/polynomial_model.hpp"
#include "starcal/ground/models/zone_model.hpp"

namespace starcal::ground {

namespace thp = common::thp;

ThermalParams thermal_params(const Intrinsics& in, const PolynomialModel& p) {
  ThermalParams v{};
  v[thp::kF] = in.f_px;
  v[thp::kX0] = in.x0_px;
  v[thp::kY0] = in.y0_px;
  for (std::size_t k = 0; k < 9; ++k) {
    v[thp::kRx + k] = p.rx[k];
    v[thp::kRy + k] = p.ry[k];
  }
  return v;
}

void apply_thermal_params(const ThermalParams& v, const PolynomialModel& norm, Intrinsics& in, PolynomialModel& p) {
  in.f_px = v[thp::kF];
  in.x0_px = v[thp::kX0];
  in.y0_px = v[thp::kY0];
  p = norm;
  for (std::size_t k = 0; k < 9; ++k) {
    p.rx[k] = v[thp::kRx + k];
    p.ry[k] = v[thp::kRy + k];
  }
}

void thermal_optics_at(const CalibrationModel& table, double t, Intrinsics& in, PolynomialModel& p, bool& outside) {
  in = table.intrinsics;
  p = table.polynomial;
  outside = false;
  if (!table.thermal) return;
  const common::ThermalModel& m = *table.thermal;
  const double used = common::thermal_used_temperature(m, t, outside);
  const ThermalParams base = thermal_params(table.intrinsics, table.polynomial);
  ThermalParams v{};
  for (std::size_t k = 0; k < common::kThermalParams; ++k) v[k] = common::thermal_parameter(m, k, base[k], used);
  apply_thermal_params(v, table.polynomial, in, p);
}

namespace {

/// f, x0, y0 under a fixed alignment on the core nodes: eq. 5 is then
/// linear in them (x = x0 − f·wx/wz, y = y0 − f·wy/wz), so one least squares.
Intrinsics fit_intrinsics(const Campaign& c, const Alignment& al, double core_half_deg) {
  const CoreSelection core = select_core(c, core_half_deg);
  const Eigen::Matrix3d A = alignment_matrix(al);
  const auto n = static_cast<Eigen::Index>(core.node_indices.size());
  Eigen::MatrixXd M = Eigen::MatrixXd::Zero(2 * n, 3);
  Eigen::VectorXd b(2 * n);
  for (Eigen::Index k = 0; k < n; ++k) {
    const auto& node = c.nodes[static_cast<std::size_t>(core.node_indices[static_cast<std::size_t>(k)])];
    const Eigen::Vector3d w = A * turntable_direction(node.azimuth_deg * kDegToRad, node.elevation_deg * kDegToRad);
    M(2 * k, 0) = -w.x() / w.z();
    M(2 * k, 1) = 1.0;
    M(2 * k + 1, 0) = -w.y() / w.z();
    M(2 * k + 1, 2) = 1.0;
    b[2 * k] = node.x_px;
    b[2 * k + 1] = node.y_px;
  }
  const Eigen::Vector3d s = M.colPivHouseholderQr().solve(b);
  if (!s.allFinite() || !(s[0] > 0.0)) {
    throw std::runtime_error(c.source + ": the focal length under the reference plateau's alignment is not positive");
  }
  return {s[0], s[1], s[2]};
}

PlateauOptics plateau_optics(const Plateau& pl, const Alignment& al, const PolynomialModel& norm,
                             const FitOptions& opt, const CampaignOptions& copt, const common::ScurveModel* scurve) {
  PlateauOptics o;
  o.temperature_c = pl.temperature_c;
  o.rows = pl.rows.size();
  o.sources = pl.sources;
  o.campaign = build_campaign(pl.rows, pl.lines, pl.source(), copt);
  if (scurve != nullptr) o.campaign = scurve_corrected(o.campaign, *scurve);
  o.nodes = o.campaign.present_count();
  o.intrinsics = fit_intrinsics(o.campaign, al, opt.core_half_deg);
  const ResidualField field = compute_residual_field(o.campaign, o.intrinsics, al);
  o.polynomial = fit_polynomial_in(field, norm);
  o.params = thermal_params(o.intrinsics, o.polynomial);
  for (const auto& n : field.nodes) {
    if (n.present) o.node_points.push_back({n.azimuth_deg, n.elevation_deg, n.x_px, n.y_px});
  }
  return o;
}

/// Angle error of one point corrected with optics (in, poly) and, when
/// `cells` is given, its zone cells (the mesh is the table's).
Eigen::Vector2d point_error(const Intrinsics& in, const PolynomialModel& poly, const Alignment& al,
                            const CalibrationModel* cells, const EvalPoint& p) {
  Eigen::Vector2d d;
  if (cells != nullptr) {
    CalibrationModel at = *cells;
    at.intrinsics = in;
    at.polynomial = poly;
    const ZoneCorrection z = zone_correction(at, p.x_px, p.y_px);
    d = {z.dx, z.dy};
  } else {
    d = polynomial_correction(poly, p.x_px, p.y_px);
  }
  const Eigen::Vector3d lr = reference_vector(al, p.azimuth_deg, p.elevation_deg);
  return angle_error(lr, star_vector(in, p.x_px + d.x(), p.y_px + d.y()));
}

ThermalParams evaluate(const ThermalRegression& r, double d) {
  ThermalParams v{};
  for (std::size_t k = 0; k < v.size(); ++k) v[k] = r.value[k] + d * (r.d1[k] + d * r.d2[k]);
  return v;
}

}  // namespace

ThermalRegression regress_thermal(const std::vector<double>& d, const std::vector<ThermalParams>& params, int order) {
  const auto n = static_cast<Eigen::Index>(d.size());
  const Eigen::Index cols = order + 1;
  if (d.size() != params.size() || n < cols) {
    throw std::invalid_argument("temperature regression: " + std::to_string(d.size()) + " plateaus for order " +
                                std::to_string(order));
  }
  Eigen::MatrixXd X(n, cols);
  Eigen::MatrixXd Y(n, static_cast<Eigen::Index>(common::kThermalParams));
  for (Eigen::Index i = 0; i < n; ++i) {
    const double di = d[static_cast<std::size_t>(i)];
    for (Eigen::Index c = 0; c < cols; ++c) X(i, c) = std::pow(di, static_cast<double>(c));
    for (std::size_t k = 0; k < common::kThermalParams; ++k) Y(i, static_cast<Eigen::Index>(k)) = params[static_cast<std::size_t>(i)][k];
  }
  const Eigen::MatrixXd B = X.colPivHouseholderQr().solve(Y);
  ThermalRegression r;
  r.order = order;
  r.has_standard_errors = n > cols;
  const Eigen::MatrixXd XtXi = (X.transpose() * X).inverse();
  for (std::size_t k = 0; k < common::kThermalParams; ++k) {
    const auto kk = static_cast<Eigen::Index>(k);
    r.value[k] = B(0, kk);
    r.d1[k] = B(1, kk);
    r.d2[k] = order >= 2 ? B(2, kk) : 0.0;
    if (!r.has_standard_errors) continue;
    const double s2 = (Y.col(kk) - X * B.col(kk)).squaredNorm() / static_cast<double>(n - cols);
    r.value_se[k] = std::sqrt(s2 * XtXi(0, 0));
    r.d1_se[k] = std::sqrt(s2 * XtXi(1, 1));
    r.d2_se[k] = order >= 2 ? std::sqrt(s2 * XtXi(2, 2)) : 0.0;
  }
  return r;
}

namespace {

double order_score(const AxisFigures& f) { return std::hypot(f.x_3sigma_arcsec, f.y_3sigma_arcsec); }

LeaveOnePlateauOut leave_one_plateau_out(const std::vector<PlateauOptics>& pl, const std::vector<double>& d, int order,
                                         const Alignment& al, const PolynomialModel& norm) {
  LeaveOnePlateauOut out;
  out.order = order;
  const std::size_t need = static_cast<std::size_t>(order) + 2;  // order + 1 to fit, one left out
  if (pl.size() < need) {
    out.note = "needs at least " + std::to_string(need) + " plateaus (the fit without one needs " +
               std::to_string(order + 1) + ")";
    return out;
  }
  out.available = true;
  std::vector<Eigen::Vector2d> all;
  for (std::size_t q = 0; q < pl.size(); ++q) {
    std::vector<double> dd;
    std::vector<ThermalParams> pp;
    for (std::size_t i = 0; i < pl.size(); ++i) {
      if (i == q) continue;
      dd.push_back(d[i]);
      pp.push_back(pl[i].params);
    }
    const ThermalRegression r = regress_thermal(dd, pp, order);
    Intrinsics in;
    PolynomialModel poly;
    apply_thermal_params(evaluate(r, d[q]), norm, in, poly);
    std::vector<Eigen::Vector2d> e;
    for (const auto& p : pl[q].node_points) e.push_back(point_error(in, poly, al, nullptr, p));
    out.per_plateau.push_back(three_sigma(e));
    all.insert(all.end(), e.begin(), e.end());
  }
  out.pooled = three_sigma(all);
  return out;
}

/// The order: linear unless the quadratic predicts the left-out plateaus better.
int choose_order(const std::vector<LeaveOnePlateauOut>& lopo, std::size_t plateaus, std::string& note) {
  if (plateaus == 2) {
    note = "two plateaus: linear";
    return 1;
  }
  if (!lopo[1].available) {
    note = "linear: the quadratic's leave-one-plateau-out " + lopo[1].note;
    return 1;
  }
  const bool quadratic = order_score(lopo[1].pooled) < order_score(lopo[0].pooled);
  note = std::string(quadratic ? "quadratic" : "linear") +
         ": the smaller leave-one-plateau-out figure (root sum of squares of the x and y 3 sigma)";
  return quadratic ? 2 : 1;
}

}  // namespace

std::size_t reference_plateau(const std::vector<Plateau>& plateaus) {
  const double mid = 0.5 * (plateaus.front().temperature_c + plateaus.back().temperature_c);
  std::size_t best = 0;
  for (std::size_t i = 1; i < plateaus.size(); ++i) {
    if (std::abs(plateaus[i].temperature_c - mid) < std::abs(plateaus[best].temperature_c - mid)) best = i;
  }
  return best;
}

namespace {

/// The table: optics of the regression at T_ref, the zone cells refitted
/// against them on the reference plateau's nodes.
CalibrationModel thermal_table(const ThermalFit& t, const CalibrationFit& base, const FitOptions& opt) {
  CalibrationModel m;
  m.detector_width_px = opt.detector_width_px;
  m.detector_height_px = opt.detector_height_px;
  m.alignment = base.interior.alignment;
  m.scurve = base.model.scurve;
  apply_thermal_params(t.regression.value, base.model.polynomial, m.intrinsics, m.polynomial);
  const ResidualField field = compute_residual_field(t.plateaus[t.reference].campaign, m.intrinsics, m.alignment);
  m.mesh = build_zone_mesh(field, m.polynomial);
  common::ThermalModel th;
  th.reference_c = t.plateaus[t.reference].temperature_c;
  th.lo_c = t.plateaus.front().temperature_c;
  th.hi_c = t.plateaus.back().temperature_c;
  th.order = static_cast<std::uint8_t>(t.regression.order);
  th.d1 = t.regression.d1;
  th.d2 = t.regression.d2;
  m.thermal = th;
  return m;
}

std::vector<Eigen::Vector2d> thermal_errors(const CalibrationModel& table, std::span<const EvalPoint> points,
                                            std::span<const double> temperature_c) {
  std::vector<Eigen::Vector2d> e;
  e.reserve(points.size());
  for (std::size_t k = 0; k < points.size(); ++k) {
    Intrinsics in;
    PolynomialModel poly;
    bool outside = false;
    thermal_optics_at(table, temperature_c[k], in, poly, outside);
    e.push_back(point_error(in, poly, table.alignment, &table, points[k]));
  }
  return e;
}

void evaluate_thermal(ThermalFit& t) {
  MethodResult& r = t.zone_thermal;
  r.name = "zone_thermal";
  r.description = "zone division with the temperature model: f, x0, y0 and the polynomial at each point's temperature";
  // The S-curve is removed from the validation centroids as the runtime does,
  // before the temperature model (the plateaus' nodes are corrected already).
  std::vector<EvalPoint> validation = t.reference_fit.validation_points;
  if (t.model.scurve) {
    r.description += ", on centroids with the pixel-phase (S-curve) correction from the sub-pixel scan removed first";
    for (auto& p : validation) common::scurve_apply(*t.model.scurve, p.x_px, p.y_px, p.x_px, p.y_px);
  }
  std::vector<EvalPoint> train;
  std::vector<double> train_t;
  for (const auto& p : t.plateaus) {
    train.insert(train.end(), p.node_points.begin(), p.node_points.end());
    train_t.insert(train_t.end(), p.node_points.size(), p.temperature_c);
  }
  r.train_errors = thermal_errors(t.model, train, train_t);
  r.train = three_sigma(r.train_errors);
  r.validation_errors = thermal_errors(t.model, validation, t.validation_temperature_c);
  r.validation = three_sigma(r.validation_errors);
  const MethodResult* zone = t.reference_fit.method("zone");
  std::vector<double> temps = t.validation_plateau_c;
  std::sort(temps.begin(), temps.end());
  temps.erase(std::unique(temps.begin(), temps.end()), temps.end());
  for (double temp : temps) {
    std::vector<Eigen::Vector2d> a, b;
    for (std::size_t k = 0; k < t.validation_plateau_c.size(); ++k) {
      if (t.validation_plateau_c[k] != temp) continue;
      a.push_back(r.validation_errors[k]);
      b.push_back(zone->validation_errors[k]);
    }
    t.by_temperature.push_back({temp, three_sigma(a), three_sigma(b)});
  }
}

}  // namespace

ThermalFit fit_thermal(const std::vector<Plateau>& plateaus, const TemperatureValidation& validation,
                       const FitOptions& opt, const CampaignOptions& copt, const ScurveCompensation* scurve) {
  if (plateaus.size() < 2) throw std::invalid_argument("fit_thermal: fewer than 2 plateaus");
  if (!validation.has_temperature || validation.temperature_c.size() != validation.points.size() ||
      validation.plateau_c.size() != validation.points.size()) {
    throw std::invalid_argument("fit_thermal: the validation points carry no temperature");
  }
  ThermalFit t;
  t.reference = reference_plateau(plateaus);
  t.validation_temperature_c = validation.temperature_c;
  t.validation_plateau_c = validation.plateau_c;
  const Plateau& ref = plateaus[t.reference];
  t.reference_fit = fit_calibration(build_campaign(ref.rows, ref.lines, ref.source(), copt), &validation.points, opt);
  const CalibrationFit& base = scurve != nullptr ? scurve->corrected : t.reference_fit;
  const common::ScurveModel* sc = scurve != nullptr ? &scurve->scurve.model : nullptr;
  const Alignment& al = base.interior.alignment;
  const PolynomialModel& norm = base.model.polynomial;
  std::vector<double> d;
  std::vector<ThermalParams> params;
  for (const auto& p : plateaus) {
    if (opt.progress) opt.progress("plateau optics", t.plateaus.size(), plateaus.size());
    t.plateaus.push_back(plateau_optics(p, al, norm, opt, copt, sc));
    d.push_back(p.temperature_c - ref.temperature_c);
    params.push_back(t.plateaus.back().params);
  }
  for (int order = 1; order <= 2; ++order) t.leave_one_out.push_back(leave_one_plateau_out(t.plateaus, d, order, al, norm));
  const int order = choose_order(t.leave_one_out, t.plateaus.size(), t.order_note);
  t.regression = regress_thermal(d, params, order);
  t.model = thermal_table(t, base, opt);
  evaluate_thermal(t);
  return t;
}

}  // namespace starcal::ground
