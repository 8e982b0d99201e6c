#include "starcal/ground/fit/scurve_fit.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>

#include <Eigen/Dense>
#include <unsupported/Eigen/LevenbergMarquardt>

#include "starcal/common/table_scurve_block.hpp"
#include "starcal/ground/core/geometry.hpp"
#include "starcal/ground/core/interior_orientation.hpp"
#include "starcal/ground/core/residual_field.hpp"
#include "starcal/ground/models/zone_model.hpp"

namespace starcal::ground {

namespace {

[[noreturn]] void refuse(const Scan& scan, std::size_t line, const std::string& reason) {
  throw std::runtime_error(scan.source + ":" + std::to_string(line) + ": " + reason + "; nothing written");
}

std::string fmt(double v, const char* f = "%.4g") {
  char b[48];
  std::snprintf(b, sizeof b, f, v);
  return b;
}

/// One averaged scan position as the least-squares problem sees it.
struct Obs {
  int site = 0;
  double x = 0.0, y = 0.0;    ///< measured
  double rho2 = 0.0;          ///< of the measured point
  double tx = 0.0, ty = 0.0;  ///< ideal, relative to the site's mean ideal (trend coordinates)
  double rx = 0.0, ry = 0.0;  ///< ideal − measured
  int fold[2] = {0, 0};       ///< held-out fold per axis
};

/// The shape per axis: a ramp in the centred measured phase (the windowed
/// centre of gravity's bias is close to a sawtooth whose jump lies where the
/// window's centre pixel changes, inside the measured-phase gap around 1/2,
/// where no star is ever measured) plus `harmonics` sine/cosine pairs;
/// with field dependence, the same again times rho2. Then one offset per
/// site (its affine trend's constant; the gradient comes from the campaign).
/// The ramp and harmonics have zero mean over the phase: no constant trades
/// against the site offsets.
struct Layout {
  int harmonics = 0;
  bool slope = false;
  int sites = 0;
  int shape() const { return 1 + 2 * harmonics; }
  int table() const { return slope ? 2 * shape() : shape(); }
  int unknowns() const { return table() + sites; }
};

/// Centred phase m − round(m) in [−1/2, 1/2), 0 exactly on the half pixel
/// (a table node there takes the middle of the jump).
double ramp(double a) {
  const double p = a - std::floor(a);
  if (p == 0.5) return 0.0;
  return p < 0.5 ? p : p - 1.0;
}

void shape_basis(int harmonics, double a, Eigen::Ref<Eigen::VectorXd> f) {
  const double p = a - std::floor(a);
  f(0) = ramp(a);
  for (int k = 1; k <= harmonics; ++k) {
    f(2 * k - 1) = std::sin(2.0 * kPi * k * p);
    f(2 * k) = std::cos(2.0 * kPi * k * p);
  }
}

void design_row(const Layout& L, const Obs& o, int axis, Eigen::Ref<Eigen::RowVectorXd> row) {
  row.setZero();
  Eigen::VectorXd f(L.shape());
  shape_basis(L.harmonics, axis == 0 ? o.x : o.y, f);
  row.head(L.shape()) = f.transpose();
  if (L.slope) row.segment(L.shape(), L.shape()) = o.rho2 * f.transpose();
  row(L.table() + o.site) = 1.0;
}

double target(const Obs& o, int axis) { return axis == 0 ? o.rx : o.ry; }

struct AxisSolution {
  Eigen::VectorXd x;           ///< all unknowns
  Eigen::MatrixXd covariance;  ///< of the unknowns (formal)
  double rss = 0.0;
  std::size_t n = 0;
};

/// Least squares on one axis over the observations with use(o). False when singular.
template <class Use>
bool solve_axis(const Layout& L, const std::vector<Obs>& obs, int axis, Use use, AxisSolution& out) {
  const int p = L.unknowns();
  Eigen::MatrixXd N = Eigen::MatrixXd::Zero(p, p);
  Eigen::VectorXd rhs = Eigen::VectorXd::Zero(p);
  Eigen::RowVectorXd row(p);
  std::size_t n = 0;
  for (const auto& o : obs) {
    if (!use(o)) continue;
    design_row(L, o, axis, row);
    N.noalias() += row.transpose() * row;
    rhs.noalias() += row.transpose() * target(o, axis);
    ++n;
  }
  if (n <= static_cast<std::size_t>(p)) return false;
  Eigen::FullPivLU<Eigen::MatrixXd> lu(N);
  lu.setThreshold(1e-10);
  if (!lu.isInvertible()) return false;
  const Eigen::MatrixXd Ninv = lu.inverse();
  out.x = Ninv * rhs;
  out.n = n;
  out.rss = 0.0;
  for (const auto& o : obs) {
    if (!use(o)) continue;
    design_row(L, o, axis, row);
    const double e = target(o, axis) - row.dot(out.x);
    out.rss += e * e;
  }
  out.covariance = (out.rss / static_cast<double>(n - static_cast<std::size_t>(p))) * Ninv;
  return out.x.allFinite();
}

/// The ScurveModel table of a fitted shape: its value at the bins' nodes.
/// Also the linear map from the shape's unknowns to the table (for errors).
Eigen::MatrixXd tabulation(const Layout& L, int bins) {
  Eigen::MatrixXd T = Eigen::MatrixXd::Zero(2 * bins, L.table());
  Eigen::VectorXd f(L.shape());
  for (int k = 0; k < bins; ++k) {
    shape_basis(L.harmonics, static_cast<double>(k) / bins, f);
    T.block(k, 0, 1, L.shape()) = f.transpose();
    if (L.slope) T.block(bins + k, L.shape(), 1, L.shape()) = f.transpose();
  }
  return T;
}

void fill_axis(const Layout& L, int bins, const Eigen::VectorXd& x, std::array<double, common::kScurveMaxBins>& base,
               std::array<double, common::kScurveMaxBins>& slope) {
  const Eigen::VectorXd t = tabulation(L, bins) * x.head(L.table());
  base.fill(0.0);
  slope.fill(0.0);
  for (int k = 0; k < bins; ++k) {
    base[static_cast<std::size_t>(k)] = t(k);
    slope[static_cast<std::size_t>(k)] = t(bins + k);
  }
}

/// Held-out fold of a measured coordinate: strips of 1/kFoldStrips px of
/// measured phase, every `folds`-th strip in one fold. Positions of one step
/// share their phase on that axis, so holding out single positions would
/// leave their phase in the training data; holding out strips tests what a
/// star needs, the table between the phases the scan measured.
constexpr int kFoldStrips = 24;
int fold_of(double a, int folds) {
  const double p = a - std::floor(a);
  const int strip = std::min(static_cast<int>(p * kFoldStrips), kFoldStrips - 1);
  return strip % folds;
}

InteriorOrientationFit core_fit(const Campaign& c, const FitOptions& opt) {
  const CoreSelection core = select_core(c, opt.core_half_deg);
  std::vector<PinholeObservation> obs;
  for (int k : core.node_indices) {
    const auto& n = c.nodes[static_cast<std::size_t>(k)];
    obs.push_back({n.azimuth_deg * kDegToRad, n.elevation_deg * kDegToRad, n.x_px, n.y_px});
  }
  InteriorOrientationFit io;
  try {
    io = fit_interior_orientation(obs);
  } catch (const std::runtime_error& e) {  // the solver does not know the file: name it
    throw std::runtime_error(c.source + ": " + e.what() + " (S-curve-corrected nodes); nothing written");
  }
  if (!io.converged) {
    throw std::runtime_error(c.source + ": the pinhole/alignment fit on S-curve-corrected nodes did not converge (" +
                             io.lm_status_text + "); nothing written");
  }
  return io;
}

/// Largest difference of two models' corrections over the phase at rho2 = 0
/// and 1, and at the scan sites (there a moved centre shows too).
double model_change(const common::ScurveModel& a, const common::ScurveModel& b,
                    const std::vector<ScurveSiteFigures>& sites) {
  double d = 0.0;
  for (int k = 0; k < 256; ++k) {
    const double p = (k + 0.5) / 256.0;
    for (double rho2 : {0.0, 1.0}) {
      d = std::max(d, std::abs(common::scurve_axis_correction(a.x_base, a.x_slope, a.bins, p, rho2) -
                               common::scurve_axis_correction(b.x_base, b.x_slope, b.bins, p, rho2)));
      d = std::max(d, std::abs(common::scurve_axis_correction(a.y_base, a.y_slope, a.bins, p, rho2) -
                               common::scurve_axis_correction(b.y_base, b.y_slope, b.bins, p, rho2)));
    }
    for (const auto& s : sites) {
      const double x = std::floor(s.x_px) + p, y = std::floor(s.y_px) + p;
      double ax = 0.0, ay = 0.0, bx = 0.0, by = 0.0;
      common::scurve_apply(a, x, y, ax, ay);
      common::scurve_apply(b, x, y, bx, by);
      d = std::max({d, std::abs(ax - bx), std::abs(ay - by)});
    }
  }
  return d;
}


// ---- The centre of the field dependence ----
//
// The PSF widens with the distance from the optical axis, which the 6° core
// cannot place: its principal point trades against the alignment's tilt and
// lands tens of pixels off. rho2 about the wrong point orders the sites' PSF
// widths wrongly (about 0.035 in rho2, ~0.005 px of S-curve, at a site 6° out
// with the point 30 px off). So the centre is estimated from the scan too:
// for a given centre the tables and site offsets are linear and solved
// exactly (variable projection), leaving two unknowns for Levenberg–Marquardt.
// It is kept only when the held-out scan figure improves on the principal
// point (a scan whose sites cannot tell the centre falls back).

/// The rows of one axis: the shape basis at the measured phase (independent
/// of the centre), the site, the target and the measured position.
struct AxisRows {
  Eigen::MatrixXd shape;
  std::vector<int> site;
  Eigen::VectorXd target, x, y;
  Eigen::Index size() const { return target.size(); }
};

template <class Use>
AxisRows axis_rows(const Layout& L, const std::vector<Obs>& obs, int axis, Use use) {
  Eigen::Index n = 0;
  for (const auto& o : obs) n += use(o) ? 1 : 0;
  AxisRows r;
  r.shape.resize(n, L.shape());
  r.site.reserve(static_cast<std::size_t>(n));
  r.target.resize(n);
  r.x.resize(n);
  r.y.resize(n);
  Eigen::VectorXd f(L.shape());
  Eigen::Index i = 0;
  for (const auto& o : obs) {
    if (!use(o)) continue;
    shape_basis(L.harmonics, axis == 0 ? o.x : o.y, f);
    r.shape.row(i) = f.transpose();
    r.site.push_back(o.site);
    r.target(i) = target(o, axis);
    r.x(i) = o.x;
    r.y(i) = o.y;
    ++i;
  }
  return r;
}

/// The design of the rows with rho2 about centre c (the columns of design_row).
Eigen::MatrixXd centred_design(const Layout& L, const AxisRows& r, const Eigen::Vector2d& c, double inv_radius2) {
  const int s = L.shape();
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(r.size(), L.unknowns());
  A.leftCols(s) = r.shape;
  for (Eigen::Index i = 0; i < r.size(); ++i) {
    const double dx = r.x(i) - c.x(), dy = r.y(i) - c.y();
    A.block(i, s, 1, s) = ((dx * dx + dy * dy) * inv_radius2) * r.shape.row(i);
    A(i, L.table() + r.site[static_cast<std::size_t>(i)]) = 1.0;
  }
  return A;
}

/// The linear unknowns at centre c; false when singular.
bool solve_at(const Layout& L, const AxisRows& r, const Eigen::Vector2d& c, double inv_radius2, Eigen::VectorXd& x) {
  if (r.size() <= L.unknowns()) return false;
  const Eigen::MatrixXd A = centred_design(L, r, c, inv_radius2);
  const Eigen::LDLT<Eigen::MatrixXd> ldlt(A.transpose() * A);
  if (ldlt.info() != Eigen::Success || !ldlt.isPositive() || !(ldlt.rcond() > 1e-14)) return false;
  x = ldlt.solve(A.transpose() * r.target);
  return x.allFinite();
}

/// Residuals of both axes (one PSF, one centre) with the linear unknowns
/// eliminated; the centre in units of `scale_px` for conditioning.
struct CentreResiduals : Eigen::DenseFunctor<double> {
  const Layout* layout;
  const AxisRows* rows[2];
  double inv_radius2, scale_px;

  CentreResiduals(const Layout& L, const AxisRows& rx, const AxisRows& ry, double inv_r2, double scale)
      : Eigen::DenseFunctor<double>(2, static_cast<int>(rx.size() + ry.size())), layout(&L), rows{&rx, &ry},
        inv_radius2(inv_r2), scale_px(scale) {}

  int operator()(const InputType& u, ValueType& f) const {
    const Eigen::Vector2d c = Eigen::Vector2d(u(0), u(1)) * scale_px;
    Eigen::Index at = 0;
    for (const AxisRows* r : rows) {
      Eigen::VectorXd x;
      if (!solve_at(*layout, *r, c, inv_radius2, x)) {
        f.setConstant(1.0);  // 1 px at every row: worse than any solution, the step is rejected
        return 0;
      }
      f.segment(at, r->size()) = r->target - centred_design(*layout, *r, c, inv_radius2) * x;
      at += r->size();
    }
    return 0;
  }
  /// Central differences (also the Jacobian of the centre's standard error).
  int df(const InputType& u, JacobianType& J) const {
    constexpr double h = 1e-4;  // in units of scale_px: ~0.07 px
    ValueType fp(values()), fm(values());
    for (int k = 0; k < 2; ++k) {
      InputType up = u, um = u;
      up(k) += h;
      um(k) -= h;
      (*this)(up, fp);
      (*this)(um, fm);
      J.col(k) = (fp - fm) / (2.0 * h);
    }
    return 0;
  }
};

struct CentreFit {
  bool ok = false;
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();
  Eigen::Matrix2d covariance = Eigen::Matrix2d::Zero();
};

/// The centre from the rows (Levenberg–Marquardt from `start`); the formal
/// covariance from the reduced Jacobian (whose JᵀJ is the Schur complement of
/// the full problem's, so the linear unknowns' uncertainty is accounted for).
CentreFit fit_centre(const Layout& L, const AxisRows& rx, const AxisRows& ry, const Eigen::Vector2d& start,
                     double inv_radius2) {
  CentreFit out;
  const double scale = 1.0 / std::sqrt(inv_radius2);
  CentreResiduals problem(L, rx, ry, inv_radius2, scale);
  Eigen::LevenbergMarquardt<CentreResiduals> lm(problem);
  lm.setMaxfev(60);
  Eigen::VectorXd u = start / scale;
  lm.minimize(u);
  if (!u.allFinite()) return out;
  out.centre = u * scale;
  Eigen::VectorXd xx, xy;
  if (!solve_at(L, rx, out.centre, inv_radius2, xx) || !solve_at(L, ry, out.centre, inv_radius2, xy)) return out;
  Eigen::VectorXd f(problem.values());
  Eigen::MatrixXd J(problem.values(), 2);
  problem(u, f);
  problem.df(u, J);
  const double dof = static_cast<double>(problem.values()) - 2.0 - 2.0 * static_cast<double>(L.unknowns());
  if (!(dof > 0.0)) return out;
  const Eigen::Matrix2d JtJ = J.transpose() * J;
  if (!(std::abs(JtJ.determinant()) > 0.0)) return out;
  out.covariance = (f.squaredNorm() / dof) * JtJ.inverse() * (scale * scale);
  out.ok = out.covariance.allFinite();
  return out;
}

/// Held-out sum of squares (both axes) and count of the rows of `fold`, the
/// tables fitted on the other folds with rho2 about `centre`, or, when
/// `refit`, about the centre fitted on those folds alone. False when singular.
bool held_out_at(const Layout& L, const std::vector<Obs>& obs, int fold, const Eigen::Vector2d& centre, bool refit,
                 double inv_radius2, double& ss, std::size_t& n) {
  AxisRows train[2], test[2];
  for (int axis = 0; axis < 2; ++axis) {
    train[axis] = axis_rows(L, obs, axis, [&](const Obs& o) { return o.fold[axis] != fold; });
    test[axis] = axis_rows(L, obs, axis, [&](const Obs& o) { return o.fold[axis] == fold; });
  }
  Eigen::Vector2d c = centre;
  if (refit) {
    const CentreFit cf = fit_centre(L, train[0], train[1], centre, inv_radius2);
    if (!cf.ok) return false;
    c = cf.centre;
  }
  for (int axis = 0; axis < 2; ++axis) {
    Eigen::VectorXd x;
    if (!solve_at(L, train[axis], c, inv_radius2, x)) return false;
    ss += (test[axis].target - centred_design(L, test[axis], c, inv_radius2) * x).squaredNorm();
    n += static_cast<std::size_t>(test[axis].size());
  }
  return true;
}


double rho2_about(double x, double y, const Eigen::Vector2d& c, double inv_radius2) {
  const double dx = x - c.x(), dy = y - c.y();
  return (dx * dx + dy * dy) * inv_radius2;
}

/// The centre of the field dependence for this round: the principal point,
/// or the centre fitted to the scan when the held-out figure (the same folds
/// as the shape's size, the centre refitted on each fold's training data)
/// improves on the principal point's and the centre lies on the detector.
Eigen::Vector2d choose_centre(const Layout& L, const std::vector<Obs>& obs, const Eigen::Vector2d& principal,
                              double inv_radius2, double w, double h, const ScurveFitOptions& so,
                              ScurveCentreFigures& figures) {
  figures = ScurveCentreFigures{};
  figures.principal_x_px = principal.x();
  figures.principal_y_px = principal.y();
  figures.x_px = principal.x();
  figures.y_px = principal.y();
  if (!L.slope) {
    figures.reason = "no field dependence fitted";
    return principal;
  }
  if (!so.fit_centre) {
    figures.reason = "not asked for";
    return principal;
  }
  double ss_fixed = 0.0, ss_fitted = 0.0;
  std::size_t n_fixed = 0, n_fitted = 0;
  bool ok = true;
  for (int fold = 0; fold < so.folds && ok; ++fold) {
    ok = held_out_at(L, obs, fold, principal, false, inv_radius2, ss_fixed, n_fixed) &&
         held_out_at(L, obs, fold, principal, true, inv_radius2, ss_fitted, n_fitted);
  }
  const AxisRows rx = axis_rows(L, obs, 0, [](const Obs&) { return true; });
  const AxisRows ry = axis_rows(L, obs, 1, [](const Obs&) { return true; });
  const CentreFit all = fit_centre(L, rx, ry, principal, inv_radius2);
  if (!ok || !all.ok || n_fixed == 0 || n_fitted == 0) {
    figures.reason = "the centre cannot be fitted to this scan (singular)";
    return principal;
  }
  figures.fitted_x_px = all.centre.x();
  figures.fitted_y_px = all.centre.y();
  figures.fitted_se_x_px = std::sqrt(std::max(0.0, all.covariance(0, 0)));
  figures.fitted_se_y_px = std::sqrt(std::max(0.0, all.covariance(1, 1)));
  figures.held_out_rms_principal_px = std::sqrt(ss_fixed / static_cast<double>(n_fixed));
  figures.held_out_rms_fitted_px = std::sqrt(ss_fitted / static_cast<double>(n_fitted));
  figures.candidates_evaluated = true;
  const bool on_detector = all.centre.x() >= -0.5 && all.centre.x() < w - 0.5 && all.centre.y() >= -0.5 &&
                           all.centre.y() < h - 0.5;
  if (!on_detector) {
    figures.reason = "the fitted centre lies off the detector";
    return principal;
  }
  if (!(figures.held_out_rms_fitted_px < figures.held_out_rms_principal_px)) {
    figures.reason = "the fitted centre does not improve the held-out scan figure";
    return principal;
  }
  figures.fitted = true;
  figures.reason = "the fitted centre improves the held-out scan figure";
  figures.x_px = all.centre.x();
  figures.y_px = all.centre.y();
  return all.centre;
}

}  // namespace

Campaign scurve_corrected(const Campaign& campaign, const common::ScurveModel& model) {
  Campaign c = campaign;
  for (auto& n : c.nodes) {
    if (n.present) common::scurve_apply(model, n.x_px, n.y_px, n.x_px, n.y_px);
  }
  return c;
}

std::vector<TurntablePoint> scurve_corrected(const std::vector<TurntablePoint>& points, const common::ScurveModel& model) {
  std::vector<TurntablePoint> out = points;
  for (auto& p : out) common::scurve_apply(model, p.x_px, p.y_px, p.x_px, p.y_px);
  return out;
}

namespace {

/// Refuses a scan position off the detector and a site with too few
/// positions, before anything is fitted.
void check_scan_sites(const Scan& scan, const FitOptions& opt, const ScurveFitOptions& so) {
  const double w = opt.detector_width_px, h = opt.detector_height_px;
  for (const auto& site : scan.sites) {
    for (const auto& p : site.points) {
      if (!(p.x_px >= -0.5 && p.x_px < w - 0.5 && p.y_px >= -0.5 && p.y_px < h - 0.5)) {
        refuse(scan, p.line, "scan centroid (" + fmt(p.x_px, "%.3f") + ", " + fmt(p.y_px, "%.3f") + ") lies off the " +
                                 std::to_string(opt.detector_width_px) + "x" + std::to_string(opt.detector_height_px) +
                                 " detector");
      }
    }
    if (static_cast<int>(site.points.size()) < so.min_positions) {
      refuse(scan, site.first_line,
             "the scan cannot determine the S-curve: the site at azimuth " + fmt(site.azimuth_deg) + ", elevation " +
                 fmt(site.elevation_deg) + " deg has " + std::to_string(site.points.size()) + " positions, at least " +
                 std::to_string(so.min_positions) + " are needed");
    }
  }
}

/// d(ideal − measured)/d(position) at a site, from the campaign's zone
/// model (central differences 2 px either side).
Eigen::Matrix2d campaign_gradient(const CalibrationModel& zone, const Eigen::Vector2d& at) {
  const double d = 2.0;
  const ZoneCorrection xp = zone_correction(zone, at.x() + d, at.y());
  const ZoneCorrection xm = zone_correction(zone, at.x() - d, at.y());
  const ZoneCorrection yp = zone_correction(zone, at.x(), at.y() + d);
  const ZoneCorrection ym = zone_correction(zone, at.x(), at.y() - d);
  Eigen::Matrix2d G;
  G << (xp.dx - xm.dx) / (2 * d), (yp.dx - ym.dx) / (2 * d), (xp.dy - xm.dy) / (2 * d), (yp.dy - ym.dy) / (2 * d);
  return G;
}

/// What one round of the S-curve fit works from: the round's core fit and
/// the campaign's zone model from it, and the scaling of rho2.
struct RoundFrame {
  const InteriorOrientationFit& io;
  const CalibrationModel& zone;
  double inv_radius2 = 0.0;
  double w = 0.0, h = 0.0;
};

/// The observations of one scan site: each position's ideal point by the
/// round's alignment and interior orientation, less the measured one and
/// the site's affine trend (its gradient from the campaign). Fills the
/// site's figures; refuses a site off the detector or spanning too little.
void site_observations(const Scan& scan, std::size_t s, const RoundFrame& rf, const ScurveFitOptions& so,
                       ScurveSiteFigures& f, std::vector<Obs>& obs) {
  const auto& site = scan.sites[s];
  const auto& io = rf.io;
  const Eigen::Matrix3d A = alignment_matrix(io.alignment);
  std::vector<Eigen::Vector2d> ideal;
  Eigen::Vector2d mean_ideal = Eigen::Vector2d::Zero(), mean_meas = Eigen::Vector2d::Zero();
  Eigen::Vector2d lo = Eigen::Vector2d::Constant(1e300), hi = -lo;
  for (const auto& p : site.points) {
    const Eigen::Vector3d v = A * turntable_direction(p.azimuth_deg * kDegToRad, p.elevation_deg * kDegToRad);
    const Eigen::Vector2d q = v.z() > 0 ? pinhole_project(io.intrinsics, v) : Eigen::Vector2d::Constant(1e300);
    if (!(q.x() >= -0.5 - 1.0 && q.x() < rf.w + 0.5 && q.y() >= -1.5 && q.y() < rf.h + 0.5)) {
      refuse(scan, p.line, "scan position (azimuth " + fmt(p.azimuth_deg) + ", elevation " + fmt(p.elevation_deg) +
                               " deg) lies off the detector by the campaign's alignment and interior orientation");
    }
    ideal.push_back(q);
    mean_ideal += q;
    mean_meas += Eigen::Vector2d(p.x_px, p.y_px);
    lo = lo.cwiseMin(q);
    hi = hi.cwiseMax(q);
  }
  const double count = static_cast<double>(site.points.size());
  mean_ideal /= count;
  mean_meas /= count;
  f.azimuth_deg = site.azimuth_deg;
  f.elevation_deg = site.elevation_deg;
  f.x_px = mean_meas.x();
  f.y_px = mean_meas.y();
  f.positions = site.points.size();
  f.first_line = site.first_line;
  f.span_x_px = hi.x() - lo.x();
  f.span_y_px = hi.y() - lo.y();
  if (f.span_x_px < so.min_span_px || f.span_y_px < so.min_span_px) {
    refuse(scan, site.first_line,
           "the scan cannot determine the S-curve: the site at azimuth " + fmt(site.azimuth_deg) + ", elevation " +
               fmt(site.elevation_deg) + " deg spans " + fmt(f.span_x_px, "%.3f") + " x " + fmt(f.span_y_px, "%.3f") +
               " px; the S-curve repeats every pixel, so each site must span at least " + fmt(so.min_span_px) +
               " px on both axes (e.g. 12 steps of 1/12 px)");
  }
  const Eigen::Matrix2d G = campaign_gradient(rf.zone, mean_meas);
  const double dx0 = mean_meas.x() - io.intrinsics.x0_px, dy0 = mean_meas.y() - io.intrinsics.y0_px;
  f.rho2 = (dx0 * dx0 + dy0 * dy0) * rf.inv_radius2;
  for (std::size_t k = 0; k < site.points.size(); ++k) {
    const auto& p = site.points[k];
    Obs o;
    o.site = static_cast<int>(s);
    o.x = p.x_px;
    o.y = p.y_px;
    const double dx = p.x_px - io.intrinsics.x0_px, dy = p.y_px - io.intrinsics.y0_px;
    o.rho2 = (dx * dx + dy * dy) * rf.inv_radius2;
    o.tx = ideal[k].x() - mean_ideal.x();
    o.ty = ideal[k].y() - mean_ideal.y();
    const Eigen::Vector2d trend = G * Eigen::Vector2d(o.tx, o.ty);
    o.rx = ideal[k].x() - p.x_px - trend.x();
    o.ry = ideal[k].y() - p.y_px - trend.y();
    o.fold[0] = fold_of(o.x, so.folds);
    o.fold[1] = fold_of(o.y, so.folds);
    obs.push_back(o);
  }
}

/// The shape's size (number of harmonics) by held-out phase strips: the
/// candidate with the smallest held-out rms. Every candidate's figure goes
/// into `candidates`; -1 when every candidate is singular.
int choose_harmonics(const std::vector<Obs>& obs, bool slope, int nsites, const ScurveFitOptions& so,
                     std::vector<ScurveCandidate>& candidates, double& best) {
  candidates.clear();
  int best_h = -1;
  best = std::numeric_limits<double>::infinity();
  for (int harmonics : so.harmonic_candidates) {
    const Layout L{harmonics, slope, nsites};
    double ss = 0.0;
    std::size_t n = 0;
    bool ok = true;
    for (int fold = 0; fold < so.folds && ok; ++fold) {
      for (int axis = 0; axis < 2 && ok; ++axis) {
        AxisSolution sol;
        ok = solve_axis(L, obs, axis, [&](const Obs& o) { return o.fold[axis] != fold; }, sol);
        if (!ok) break;
        Eigen::RowVectorXd row(L.unknowns());
        for (const auto& o : obs) {
          if (o.fold[axis] != fold) continue;
          design_row(L, o, axis, row);
          const double e = target(o, axis) - row.dot(sol.x);
          ss += e * e;
          ++n;
        }
      }
    }
    if (!ok || n == 0) continue;
    const double rms = std::sqrt(ss / static_cast<double>(n));
    candidates.push_back({harmonics, rms});
    if (rms < best) {
      best = rms;
      best_h = harmonics;
    }
  }
  return best_h;
}

/// The table: the fewest bins that reproduce the fitted shape at every
/// scan position to well below the noise (the half-pixel jump must fall
/// between two nodes inside the measured-phase gap). Sets
/// tabulation_rms to that of the bins returned.
int choose_bins(const Layout& L, const std::vector<Obs>& obs, const AxisSolution& sx, const AxisSolution& sy,
                const ScurveFitOptions& so, double& tabulation_rms) {
  int best_bins = 0;
  tabulation_rms = 0.0;
  for (int bins : so.bin_candidates) {
    if (bins < common::kScurveMinBins || bins > common::kScurveMaxBins) continue;
    std::array<double, common::kScurveMaxBins> bx{}, sxl{}, by{}, syl{};
    fill_axis(L, bins, sx.x, bx, sxl);
    fill_axis(L, bins, sy.x, by, syl);
    double ss = 0.0;
    Eigen::RowVectorXd row(L.unknowns());
    const int tb = L.table();
    for (const auto& o : obs) {
      design_row(L, o, 0, row);
      const double ex = row.head(tb).dot(sx.x.head(tb)) -
                        common::scurve_axis_correction(bx, sxl, static_cast<std::uint16_t>(bins), o.x, o.rho2);
      design_row(L, o, 1, row);
      const double ey = row.head(tb).dot(sy.x.head(tb)) -
                        common::scurve_axis_correction(by, syl, static_cast<std::uint16_t>(bins), o.y, o.rho2);
      ss += ex * ex + ey * ey;
    }
    best_bins = bins;
    tabulation_rms = std::sqrt(ss / (2.0 * static_cast<double>(obs.size())));
    if (tabulation_rms <= so.max_tabulation_rms_px) break;
  }
  if (best_bins == 0) throw std::invalid_argument("fit_scurve: no usable bin count among the candidates");
  return best_bins;
}

/// Standard errors of the table values, through the tabulation's linear map.
void table_standard_errors(const Layout& L, int bins, const AxisSolution& sx, const AxisSolution& sy, ScurveFit& fit) {
  const Eigen::MatrixXd T = tabulation(L, bins);
  const int tb = L.table();
  const Eigen::MatrixXd Vx = T * sx.covariance.topLeftCorner(tb, tb) * T.transpose();
  const Eigen::MatrixXd Vy = T * sy.covariance.topLeftCorner(tb, tb) * T.transpose();
  fit.se_x_base.assign(static_cast<std::size_t>(bins), 0.0);
  fit.se_y_base = fit.se_x_base;
  fit.se_x_slope = fit.se_x_base;
  fit.se_y_slope = fit.se_x_base;
  for (int k = 0; k < bins; ++k) {
    const auto i = static_cast<std::size_t>(k);
    fit.se_x_base[i] = std::sqrt(std::max(0.0, Vx(k, k)));
    fit.se_y_base[i] = std::sqrt(std::max(0.0, Vy(k, k)));
    fit.se_x_slope[i] = std::sqrt(std::max(0.0, Vx(bins + k, bins + k)));
    fit.se_y_slope[i] = std::sqrt(std::max(0.0, Vy(bins + k, bins + k)));
  }
}

/// Residuals and per-site figures of the tabulated model; refuses residuals
/// too large for a pixel-phase bias.
void residual_figures(const Scan& scan, const Layout& L, const std::vector<Obs>& obs, const AxisSolution& sx,
                      const AxisSolution& sy, const ScurveFitOptions& so, std::vector<ScurveSiteFigures>& figs,
                      ScurveFit& fit) {
  const common::ScurveModel& model = fit.model;
  const int tb = L.table();
  double ssx_all = 0.0, ssy_all = 0.0;
  for (std::size_t s = 0; s < figs.size(); ++s) {
    auto& f = figs[s];
    double lo_x = 1e300, hi_x = -1e300, lo_y = 1e300, hi_y = -1e300, ssx = 0.0, ssy = 0.0, vx = 0.0, vy = 0.0;
    std::size_t n = 0;
    Eigen::RowVectorXd row(L.unknowns());
    for (const auto& o : obs) {
      if (o.site != static_cast<int>(s)) continue;
      const double cx = common::scurve_axis_correction(model.x_base, model.x_slope, model.bins, o.x, o.rho2);
      const double cy = common::scurve_axis_correction(model.y_base, model.y_slope, model.bins, o.y, o.rho2);
      lo_x = std::min(lo_x, cx);
      hi_x = std::max(hi_x, cx);
      lo_y = std::min(lo_y, cy);
      hi_y = std::max(hi_y, cy);
      const double ex = o.rx - cx - sx.x(tb + o.site), ey = o.ry - cy - sy.x(tb + o.site);
      ssx += ex * ex;
      ssy += ey * ey;
      // Standard error of the correction where the site's stars fall.
      design_row(L, o, 0, row);
      vx += row.head(tb).dot(sx.covariance.topLeftCorner(tb, tb) * row.head(tb).transpose());
      design_row(L, o, 1, row);
      vy += row.head(tb).dot(sy.covariance.topLeftCorner(tb, tb) * row.head(tb).transpose());
      ++n;
    }
    ssx_all += ssx;
    ssy_all += ssy;
    f.amplitude_x_px = 0.5 * (hi_x - lo_x);
    f.amplitude_y_px = 0.5 * (hi_y - lo_y);
    f.residual_rms_x_px = std::sqrt(ssx / static_cast<double>(n));
    f.residual_rms_y_px = std::sqrt(ssy / static_cast<double>(n));
    f.correction_se_x_px = std::sqrt(std::max(0.0, vx / static_cast<double>(n)));
    f.correction_se_y_px = std::sqrt(std::max(0.0, vy / static_cast<double>(n)));
  }
  fit.residual_rms_x_px = std::sqrt(ssx_all / static_cast<double>(obs.size()));
  fit.residual_rms_y_px = std::sqrt(ssy_all / static_cast<double>(obs.size()));
  if (fit.residual_rms_x_px > so.max_residual_rms_px || fit.residual_rms_y_px > so.max_residual_rms_px) {
    refuse(scan, scan.sites.front().first_line,
           "the scan residuals (rms " + fmt(fit.residual_rms_x_px, "%.3f") + " / " + fmt(fit.residual_rms_y_px, "%.3f") +
               " px after each site's affine trend and the S-curve) are not a pixel-phase bias: is the scan from "
               "this sensor and turntable?");
  }
}

/// One round of the S-curve fit from the round's core fit: observations,
/// shape size, centre, both axes' least squares, the table and its
/// figures. Sets fit (model, figures; last_change_px against the previous
/// model when have_model).
void fit_scurve_round(const Scan& scan, const RoundFrame& rf, const ScurveFitOptions& so, bool have_model,
                      std::vector<ScurveSiteFigures>& figs, ScurveFit& fit) {
  // Observations from this round's alignment and interior orientation. The
  // gradient of each site's affine trend is the campaign's: the zone model
  // of (ideal − measured) over the nodes, differentiated at the site. Left
  // free, it would trade against the shape's ramp (a sawtooth whose jump
  // falls in the measured-phase gap is a linear trend over a site that
  // does not cross the gap); nodes degrees apart give it to ~1e-3 px/px.
  std::vector<Obs> obs;
  double rho2_min = std::numeric_limits<double>::infinity(), rho2_max = -rho2_min;
  for (std::size_t s = 0; s < scan.sites.size(); ++s) {
    site_observations(scan, s, rf, so, figs[s], obs);
    rho2_min = std::min(rho2_min, figs[s].rho2);
    rho2_max = std::max(rho2_max, figs[s].rho2);
  }
  const bool slope = rho2_max - rho2_min >= so.min_rho2_spread;
  const int nsites = static_cast<int>(scan.sites.size());
  double best = 0.0;
  const int best_h = choose_harmonics(obs, slope, nsites, so, fit.candidates, best);
  if (best_h < 0) {
    refuse(scan, scan.sites.front().first_line,
           "the scan cannot determine the S-curve: the least-squares problem is singular for every shape size");
  }
  const Layout L{best_h, slope, nsites};
  fit.held_out_rms_px = best;
  const Eigen::Vector2d principal(rf.io.intrinsics.x0_px, rf.io.intrinsics.y0_px);
  const Eigen::Vector2d centre = choose_centre(L, obs, principal, rf.inv_radius2, rf.w, rf.h, so, fit.centre);
  if (fit.centre.fitted) {
    fit.held_out_rms_px = fit.centre.held_out_rms_fitted_px;
    for (auto& o : obs) o.rho2 = rho2_about(o.x, o.y, centre, rf.inv_radius2);
    for (auto& f : figs) f.rho2 = rho2_about(f.x_px, f.y_px, centre, rf.inv_radius2);
  }
  AxisSolution sx, sy;
  const auto all = [](const Obs&) { return true; };
  if (!solve_axis(L, obs, 0, all, sx) || !solve_axis(L, obs, 1, all, sy)) {
    refuse(scan, scan.sites.front().first_line, "the scan cannot determine the S-curve: the least-squares problem is singular");
  }
  const int best_bins = choose_bins(L, obs, sx, sy, so, fit.tabulation_rms_px);
  common::ScurveModel model;
  model.bins = static_cast<std::uint16_t>(best_bins);
  model.centre_x_px = centre.x();
  model.centre_y_px = centre.y();
  model.inv_radius2 = rf.inv_radius2;
  fill_axis(L, best_bins, sx.x, model.x_base, model.x_slope);
  fill_axis(L, best_bins, sy.x, model.y_base, model.y_slope);
  fit.last_change_px = have_model ? model_change(model, fit.model, figs) : std::numeric_limits<double>::infinity();
  fit.model = model;
  fit.field_dependence = slope;
  fit.harmonics = best_h;
  fit.positions = obs.size();
  table_standard_errors(L, best_bins, sx, sy, fit);
  residual_figures(scan, L, obs, sx, sy, so, figs, fit);
}

}  // namespace

ScurveFit fit_scurve(const Campaign& campaign, const Scan& scan, const FitOptions& opt, const ScurveFitOptions& so) {
  if (scan.sites.empty()) refuse(scan, 0, "the scan holds no site");
  if (so.folds < 2) throw std::invalid_argument("fit_scurve: at least 2 folds");
  check_scan_sites(scan, opt, so);
  const double w = opt.detector_width_px, h = opt.detector_height_px;
  const double hx = (w - 1.0) / 2.0, hy = (h - 1.0) / 2.0;
  const double inv_radius2 = 1.0 / (hx * hx + hy * hy);
  ScurveFit fit;
  fit.folds = so.folds;
  Campaign corrected = campaign;
  InteriorOrientationFit io = core_fit(corrected, opt);
  std::vector<ScurveSiteFigures> figs(scan.sites.size());
  for (int round = 1; round <= so.max_rounds; ++round) {
    const CalibrationModel zone = fit_zone_model(compute_residual_field(corrected, io.intrinsics, io.alignment));
    fit_scurve_round(scan, RoundFrame{io, zone, inv_radius2, w, h}, so, round > 1, figs, fit);
    fit.rounds = round;
    fit.intrinsics = io.intrinsics;
    fit.alignment = io.alignment;
    if (fit.last_change_px < so.convergence_px) break;
    // Next round: the alignment and interior orientation from corrected nodes.
    corrected = scurve_corrected(campaign, fit.model);
    io = core_fit(corrected, opt);
  }
  fit.sites = figs;
  fit.phase_slope_px_per_px = common::scurve_phase_slope(fit.model, w, h);
  return fit;
}

std::optional<std::string> scurve_phase_slope_rejection(const ScurveFit& fit) {
  if (!(fit.phase_slope_px_per_px > common::kScurveMaxPhaseSlope)) return std::nullopt;
  return "the S-curve from the scan changes by " + fmt(fit.phase_slope_px_per_px, "%.2f") +
         " px of correction per px of centroid, above the " + fmt(common::kScurveMaxPhaseSlope, "%.0f") +
         " px/px every runtime accepts (a rounding of the centroid would be amplified that much): the table is "
         "written without the S-curve";
}

AxisFigures true_frame_figures(const CalibrationFit& fit, std::span<const TurntableRow> measured,
                               std::span<const Eigen::Vector3d> true_direction, const common::ScurveModel* scurve) {
  if (measured.size() != true_direction.size()) throw std::invalid_argument("true_frame_figures: sizes differ");
  const DistortionModel* zone = fit.fitted("zone");
  if (zone == nullptr) throw std::invalid_argument("true_frame_figures: the fit has no zone model");
  std::vector<Eigen::Vector3d> computed;
  for (const auto& r : measured) {
    double x = r.x_px, y = r.y_px;
    if (scurve != nullptr) common::scurve_apply(*scurve, x, y, x, y);
    const Eigen::Vector2d d = zone->correction(x, y);
    computed.push_back(star_vector(fit.interior.intrinsics, x + d.x(), y + d.y()));
  }
  const Eigen::Matrix3d R = best_rotation(computed, true_direction);
  std::vector<Eigen::Vector2d> err;
  for (std::size_t k = 0; k < computed.size(); ++k) err.push_back(angle_error(true_direction[k], R * computed[k]));
  return three_sigma(err);
}

std::optional<std::string> scurve_rejection(const CalibrationFit& plain, const ScurveCompensation& compensation) {
  const MethodResult* zone = plain.method("zone");
  if (zone == nullptr) return std::nullopt;
  return scurve_rejection(zone->validation, compensation.zone_scurve.validation, plain.validation_kind, "zone model");
}

namespace {

/// "x / y (max x / y)", two decimals.
std::string figures_text(const AxisFigures& f) {
  return fmt(f.x_3sigma_arcsec, "%.2f") + " / " + fmt(f.y_3sigma_arcsec, "%.2f") + " (max " + fmt(f.x_max_arcsec, "%.2f") +
         " / " + fmt(f.y_max_arcsec, "%.2f") + ")";
}

}  // namespace

std::optional<std::string> scurve_rejection(const AxisFigures& without, const AxisFigures& with,
                                            std::string_view validation_kind, std::string_view model) {
  if (!without.has_3sigma() || !with.has_3sigma()) return std::nullopt;
  const double a = without.x_3sigma_arcsec + without.y_3sigma_arcsec;
  const double b = with.x_3sigma_arcsec + with.y_3sigma_arcsec;
  if (b < a) return std::nullopt;
  return "the S-curve from the scan does not lower the " + std::string(model) + "'s held-out figure (" +
         std::string(validation_kind == "validation_set" ? "validation set" : "nodes by cross-validation") +
         ", x / y 3 sigma: " + figures_text(without) + " arcsec without it, " + figures_text(with) +
         " arcsec with it): is the scan from this sensor? The table is written without the S-curve";
}

ScurveCompensation compensate_scurve(const Campaign& campaign, const Scan& scan,
                                     const std::vector<TurntablePoint>* validation, const FitOptions& fit_options,
                                     const ScurveFitOptions& options) {
  ScurveCompensation out;
  out.scurve = fit_scurve(campaign, scan, fit_options, options);
  const Campaign corrected = scurve_corrected(campaign, out.scurve.model);
  FitOptions o = fit_options;
  o.methods = {"polynomial", "zone"};
  std::vector<TurntablePoint> corrected_validation;
  if (validation != nullptr) corrected_validation = scurve_corrected(*validation, out.scurve.model);
  out.corrected = fit_calibration(corrected, validation != nullptr ? &corrected_validation : nullptr, o);
  out.corrected.model.scurve = out.scurve.model;
  const MethodResult* zone = out.corrected.method("zone");
  if (zone == nullptr) throw std::logic_error("compensate_scurve: the zone model is not in the model list");
  out.zone_scurve = *zone;
  out.zone_scurve.name = "zone_scurve";
  out.zone_scurve.description =
      "zone division on centroids with the pixel-phase (S-curve) correction from the sub-pixel scan removed first "
      "(beyond the paper)";
  return out;
}

}  // namespace starcal::ground
