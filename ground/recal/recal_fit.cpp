// Per-frame attitude, screening, the fit of the change of optics, and the
// k-fold hold-out (recal_fit.hpp).
#include "starcal/ground/recal/recal_fit.hpp"

#include <Eigen/Dense>
#include <unsupported/Eigen/LevenbergMarquardt>

#include <algorithm>
#include <cmath>
#include <map>
#include <stdexcept>
#include <utility>

#include "starcal/ground/sky/sky_attitude.hpp"

namespace starcal::ground {

namespace {

constexpr double kRadToArcsec = 206264.80624709636;
/// Robust σ of a Rayleigh-distributed magnitude from its median.
constexpr double kRayleighMedian = 1.1774100225154747;  // sqrt(2 ln 2)
constexpr double kMadToSigma = 1.4826;

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  return *mid;
}

OpticsDelta change_from(const Eigen::VectorXd& x, const std::array<bool, 4>& free, const OpticsDelta& fixed) {
  double p[4] = {fixed.df_px, fixed.dx0_px, fixed.dy0_px, fixed.radial_px};
  Eigen::Index k = 0;
  for (int i = 0; i < 4; ++i) {
    if (free[static_cast<std::size_t>(i)]) p[i] = x(k++);
  }
  return {p[0], p[1], p[2], p[3]};
}

/// The residuals of every frame with its own attitude re-solved (variable
/// projection: the attitude is eliminated in closed form for any change).
struct ReducedResiduals {
  const RecalStars* stars;
  std::span<const StarFrame> frames;
  std::size_t count = 0;

  void operator()(const OpticsDelta& c, Eigen::VectorXd& out) const {
    out.resize(static_cast<Eigen::Index>(count));
    Eigen::Index at = 0;
    for (const StarFrame& f : frames) {
      const Eigen::Matrix3d att = frame_attitude(*stars, f.rows, c);
      for (std::size_t r : f.rows) {
        out.segment<2>(at) = star_residual(*stars, r, att, c);
        at += 2;
      }
    }
  }
};

struct ChangeFunctor : Eigen::DenseFunctor<double> {
  ReducedResiduals res;
  std::array<bool, 4> free;
  OpticsDelta fixed;
  ChangeFunctor(ReducedResiduals r, std::array<bool, 4> fr, OpticsDelta fx, int n)
      : Eigen::DenseFunctor<double>(n, static_cast<int>(r.count)), res(r), free(fr), fixed(fx) {}
  int operator()(const Eigen::VectorXd& x, Eigen::VectorXd& fvec) const {
    res(change_from(x, free, fixed), fvec);
    return 0;
  }
  /// Central differences, 1e-3 px: the residuals are close to linear in the
  /// change, so the step's truncation error is far below the noise.
  int df(const Eigen::VectorXd& x, Eigen::MatrixXd& fjac) const {
    constexpr double h = 1e-3;
    fjac.resize(values(), x.size());
    Eigen::VectorXd plus, minus;
    for (Eigen::Index k = 0; k < x.size(); ++k) {
      Eigen::VectorXd xp = x, xm = x;
      xp(k) += h;
      xm(k) -= h;
      (*this)(xp, plus);
      (*this)(xm, minus);
      fjac.col(k) = (plus - minus) / (2.0 * h);
    }
    return 0;
  }
};

const char* lm_status_text(Eigen::LevenbergMarquardtSpace::Status s) {
  using namespace Eigen::LevenbergMarquardtSpace;
  switch (s) {
    case RelativeReductionTooSmall: return "relative reduction below ftol";
    case RelativeErrorTooSmall: return "relative step below xtol";
    case RelativeErrorAndReductionTooSmall: return "relative reduction and step below tolerance";
    case CosinusTooSmall: return "gradient orthogonal to residuals";
    case TooManyFunctionEvaluation: return "too many function evaluations";
    default: return "did not converge";
  }
}

}  // namespace

std::vector<StarFrame> group_frames(std::span<const std::size_t> row_file, std::span<const long long> row_frame) {
  std::vector<StarFrame> out;
  std::map<std::pair<std::size_t, long long>, std::size_t> index;
  for (std::size_t r = 0; r < row_file.size(); ++r) {
    const auto key = std::make_pair(row_file[r], row_frame[r]);
    auto it = index.find(key);
    if (it == index.end()) {
      it = index.emplace(key, out.size()).first;
      out.push_back({row_file[r], row_frame[r], {}});
    }
    out[it->second].rows.push_back(r);
  }
  return out;
}

Eigen::Matrix3d frame_attitude(const RecalStars& s, std::span<const std::size_t> rows, const OpticsDelta& c) {
  std::vector<Eigen::Vector3d> body(rows.size()), ref(rows.size());
  for (std::size_t k = 0; k < rows.size(); ++k) {
    body[k] = recalibrated_vector(s.base[rows[k]], c);
    ref[k] = s.ref[rows[k]];
  }
  return solve_attitude_svd(body, ref);
}

Eigen::Vector2d star_residual(const RecalStars& s, std::size_t row, const Eigen::Matrix3d& att, const OpticsDelta& c) {
  const Eigen::Vector3d lc = recalibrated_vector(s.base[row], c);
  const Eigen::Vector3d lr = att * s.ref[row];
  return Eigen::Vector2d((lc.y() - lr.y()) / lr.z(), (lc.x() - lr.x()) / lr.z());
}

namespace {

/// One frame screened: drops the worst star while it is beyond the limit.
StarFrame screen_one(const RecalStars& s, const StarFrame& f, const OpticsDelta& c, double pooled_sigma,
                     double floor_rad, std::vector<RejectedStar>& rejected) {
  StarFrame kept = f;
  while (kept.rows.size() >= kMinStarsPerFrame) {
    const Eigen::Matrix3d att = frame_attitude(s, kept.rows, c);
    std::vector<double> e(kept.rows.size());
    for (std::size_t k = 0; k < e.size(); ++k) e[k] = star_residual(s, kept.rows[k], att, c).norm();
    const std::size_t worst = static_cast<std::size_t>(std::max_element(e.begin(), e.end()) - e.begin());
    const double local_sigma = median(e) / kRayleighMedian;
    const double sigma = pooled_sigma > 0.0 ? pooled_sigma : local_sigma;
    if (e[worst] <= std::max(kRejectSigma * sigma, floor_rad)) break;
    rejected.push_back({kept.rows[worst], e[worst]});
    kept.rows.erase(kept.rows.begin() + static_cast<std::ptrdiff_t>(worst));
  }
  return kept;
}

double pooled_sigma(const RecalStars& s, std::span<const StarFrame> frames, const OpticsDelta& c) {
  std::vector<double> comp;
  for (const StarFrame& f : frames) {
    if (f.rows.size() < kMinStarsPerFrame) continue;
    const Eigen::Matrix3d att = frame_attitude(s, f.rows, c);
    for (std::size_t r : f.rows) {
      const Eigen::Vector2d e = star_residual(s, r, att, c);
      comp.push_back(e.x());
      comp.push_back(e.y());
    }
  }
  const double m = median(comp);
  for (double& v : comp) v = std::fabs(v - m);
  return kMadToSigma * median(comp);
}

}  // namespace

Screening screen_frames(const RecalStars& s, std::span<const StarFrame> frames, const OpticsDelta& c, double floor_rad) {
  Screening out;
  // First each frame against its own scatter, then all against the pooled σ
  // of the frames so cleaned (a frame's own median is noisy with few stars).
  std::vector<StarFrame> first;
  for (const StarFrame& f : frames) first.push_back(screen_one(s, f, c, 0.0, floor_rad, out.rejected));
  out.pooled_sigma_rad = pooled_sigma(s, first, c);
  for (const StarFrame& f : first) {
    StarFrame kept = screen_one(s, f, c, out.pooled_sigma_rad, floor_rad, out.rejected);
    (kept.rows.size() >= kMinStarsPerFrame ? out.frames : out.skipped).push_back(std::move(kept));
  }
  return out;
}

OpticsFit fit_optics_change(const RecalStars& s, std::span<const StarFrame> frames, const FreeParameters& free,
                            const OpticsDelta& start) {
  OpticsFit out;
  out.free = {free.focal, free.principal_point, free.principal_point, free.radial};
  ReducedResiduals res{&s, frames, 0};
  for (const StarFrame& f : frames) res.count += 2 * f.rows.size();
  out.residuals = res.count;
  out.frames = frames.size();
  const int n = static_cast<int>(std::count(out.free.begin(), out.free.end(), true));
  out.change = start;
  if (n > 0) {
    ChangeFunctor fn(res, out.free, start, n);
    Eigen::VectorXd x(n);
    const double p[4] = {start.df_px, start.dx0_px, start.dy0_px, start.radial_px};
    for (int i = 0, k = 0; i < 4; ++i) {
      if (out.free[static_cast<std::size_t>(i)]) x(k++) = p[i];
    }
    Eigen::LevenbergMarquardt<ChangeFunctor> lm(fn);
    lm.setXtol(1e-12);
    lm.setFtol(1e-14);
    lm.setMaxfev(200);
    out.lm_status = lm_status_text(lm.minimize(x));
    out.iterations = static_cast<int>(lm.iterations());
    out.change = change_from(x, out.free, start);
    Eigen::MatrixXd j;
    fn.df(x, j);
    Eigen::VectorXd r;
    fn(x, r);
    const double dof = static_cast<double>(res.count) - n - 3.0 * static_cast<double>(frames.size());
    const double s2 = dof > 0 ? r.squaredNorm() / dof : 0.0;
    const Eigen::MatrixXd cov = s2 * (j.transpose() * j).ldlt().solve(Eigen::MatrixXd::Identity(n, n));
    for (int a = 0, ka = 0; a < 4; ++a) {
      if (!out.free[static_cast<std::size_t>(a)]) continue;
      for (int b = 0, kb = 0; b < 4; ++b) {
        if (!out.free[static_cast<std::size_t>(b)]) continue;
        out.covariance(a, b) = cov(ka, kb++);
      }
      ++ka;
    }
  }
  Eigen::VectorXd r;
  res(out.change, r);
  out.rms_rad = r.size() > 0 ? std::sqrt(r.squaredNorm() / static_cast<double>(r.size())) : 0.0;
  return out;
}

HoldoutFigures residual_figures(std::vector<ResidualPoint> points) {
  HoldoutFigures h;
  h.stars = points.size();
  if (points.size() >= 2) {
    double mx = 0, my = 0, sx = 0, sy = 0, qx = 0, qy = 0;
    for (const auto& p : points) {
      mx += p.ex_arcsec;
      my += p.ey_arcsec;
    }
    const double n = static_cast<double>(points.size());
    mx /= n;
    my /= n;
    for (const auto& p : points) {
      sx += (p.ex_arcsec - mx) * (p.ex_arcsec - mx);
      sy += (p.ey_arcsec - my) * (p.ey_arcsec - my);
      qx += p.ex_arcsec * p.ex_arcsec;
      qy += p.ey_arcsec * p.ey_arcsec;
    }
    h.x_3sigma_arcsec = 3.0 * std::sqrt(sx / (n - 1.0));
    h.y_3sigma_arcsec = 3.0 * std::sqrt(sy / (n - 1.0));
    h.x_rms_arcsec = std::sqrt(qx / n);
    h.y_rms_arcsec = std::sqrt(qy / n);
  }
  h.points = std::move(points);
  return h;
}

namespace {

void score_frame(const RecalStars& s, const StarFrame& f, const OpticsDelta& c, std::vector<ResidualPoint>& out) {
  const Eigen::Matrix3d att = frame_attitude(s, f.rows, c);
  for (std::size_t r : f.rows) {
    const Eigen::Vector2d e = star_residual(s, r, att, c) * kRadToArcsec;
    out.push_back({r, e.x(), e.y()});
  }
}

}  // namespace

void score_frames(const RecalStars& s, std::span<const StarFrame> frames, const OpticsDelta& c,
                  std::vector<ResidualPoint>& out) {
  for (const StarFrame& f : frames) score_frame(s, f, c, out);
}

Holdout kfold_holdout(const RecalStars& s, std::span<const StarFrame> frames, const FreeParameters& free) {
  Holdout h;
  h.folds = static_cast<int>(std::min<std::size_t>(5, frames.size()));
  if (h.folds < 2) throw std::invalid_argument("hold-out: at least two frames are needed");
  std::vector<ResidualPoint> before, after;
  for (int k = 0; k < h.folds; ++k) {
    std::vector<std::size_t> fit_idx, score_idx;
    std::vector<StarFrame> fit_frames;
    for (std::size_t i = 0; i < frames.size(); ++i) {
      if (static_cast<int>(i % static_cast<std::size_t>(h.folds)) == k) {
        score_idx.push_back(i);
      } else {
        fit_idx.push_back(i);
        fit_frames.push_back(frames[i]);
      }
    }
    const OpticsDelta c = fit_optics_change(s, fit_frames, free).change;
    for (std::size_t i : score_idx) {
      score_frame(s, frames[i], OpticsDelta{}, before);
      score_frame(s, frames[i], c, after);
    }
    h.fitted.push_back(std::move(fit_idx));
    h.scored.push_back(std::move(score_idx));
    h.fold_changes.push_back(c);
  }
  h.before = residual_figures(std::move(before));
  h.after = residual_figures(std::move(after));
  return h;
}

}  // namespace starcal::ground
