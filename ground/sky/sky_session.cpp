// The simulated sky test (see sky_session.hpp), in its steps: the checks, the
// sky's motion and the stars it can bring into the field, one frame's
// centroids, each model's attitude in that frame, the statistics.
#include "starcal/ground/sky/sky_session.hpp"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <random>
#include <set>
#include <stdexcept>

#include "starcal/ground/core/geometry.hpp"
#include "starcal/ground/sky/sky_attitude.hpp"
#include "starcal/ground/sky/sky_trend.hpp"

namespace starcal::ground {

namespace {

void check_sky_inputs(const SensorModel& sensor, const std::vector<SkyModel>& models, const SkyTestOptions& opt) {
  if (opt.frames < 2) throw std::invalid_argument("sky test: at least 2 frames are needed");
  if (!(opt.period_s > 0.0)) throw std::invalid_argument("sky test: the frame period must be positive");
  if (!(opt.mean_stars > 0.0)) throw std::invalid_argument("sky test: the mean star count must be positive");
  if (!(opt.drift_rate_deg_per_s >= 0.0)) throw std::invalid_argument("sky test: the drift rate must be non-negative");
  if (!(opt.trend_window_s >= 0.0)) throw std::invalid_argument("sky test: the trend window must be non-negative");
  if (models.empty()) throw std::invalid_argument("sky test: no model to test");
  if (!(sensor.intrinsics.f_px > 0.0)) throw std::invalid_argument("sky test: the sensor's focal length must be positive");
}

/// The sensor's attitude over the run: C(t) = R_a(ω t)·C0.
struct SkyMotion {
  Eigen::Matrix3d c0;
  Eigen::Vector3d axis;
  double omega = 0.0;     ///< rad/s
  double duration = 0.0;  ///< s
  Eigen::Matrix3d at(double t) const { return Eigen::AngleAxisd(omega * t, axis).toRotationMatrix() * c0; }
};

SkyMotion sky_motion(const SkyTestOptions& opt, std::mt19937_64& rng, std::normal_distribution<double>& gauss) {
  SkyMotion m;
  Eigen::Quaterniond q0(gauss(rng), gauss(rng), gauss(rng), gauss(rng));
  q0.normalize();
  m.c0 = q0.toRotationMatrix();
  const double psi = opt.drift_axis_deg * kDegToRad;
  m.axis = Eigen::Vector3d(std::cos(psi), std::sin(psi), 0.0);
  m.duration = opt.frames * opt.period_s;
  m.omega = opt.drift_rate_deg_per_s * kDegToRad;
  return m;
}

/// The catalogue stars that come within the field's corner radius (plus a
/// margin) of the boresight at some time of the run.
std::vector<int> candidate_stars(const SyntheticSky& sky, const SkyMotion& m, double half_diag) {
  const double reach = half_diag + 0.5 * m.omega * m.duration + 1.0 * kDegToRad;
  const Eigen::Vector3d bore_mid = m.at(0.5 * m.duration).transpose() * Eigen::Vector3d::UnitZ();
  std::vector<int> out;
  for (std::size_t i = 0; i < sky.stars.size(); ++i)
    if (sky.stars[i].direction.dot(bore_mid) > std::cos(reach)) out.push_back(static_cast<int>(i));
  return out;
}

/// What the sensor measured in one frame.
struct FrameStars {
  std::vector<Eigen::Vector3d> refs;
  std::vector<Eigen::Vector2d> centroids;
  std::vector<int> ids;
};

/// Everything a frame's observation needs, fixed for the run.
struct SkyObserver {
  const SensorModel& sensor;
  const SyntheticSky& sky;
  std::vector<int> candidates;
  double cos_field = 0.0, m_ref = 0.0;
  double lo_x = 0.0, hi_x = 0.0, lo_y = 0.0, hi_y = 0.0;
  bool magnitude_noise = true;

  void observe(const Eigen::Matrix3d& c, std::mt19937_64& rng, std::normal_distribution<double>& gauss,
               FrameStars& out) const {
    out.refs.clear();
    out.centroids.clear();
    out.ids.clear();
    for (int idx : candidates) {
      const auto& s = sky.stars[static_cast<std::size_t>(idx)];
      const Eigen::Vector3d w = c * s.direction;
      if (w.z() < cos_field) continue;
      Eigen::Vector2d p = project(sensor, w, true);
      if (!(p.x() >= lo_x && p.x() <= hi_x && p.y() >= lo_y && p.y() <= hi_y)) continue;
      const double noise = centroid_noise_px(sensor, p);
      const double sigma = magnitude_noise ? noise * std::pow(10.0, 0.2 * (s.magnitude - m_ref)) : noise;
      p += sigma * Eigen::Vector2d(gauss(rng), gauss(rng));
      out.refs.push_back(s.direction);
      out.centroids.push_back(p);
      out.ids.push_back(idx);
    }
  }
};

/// The weights of a model's stars: 1/σ² from its star_sigma, a star
/// without one at the mean weight of the others (all equal when none has one).
std::vector<double> star_weights(const std::vector<double>& sigma_sq) {
  double sum = 0.0;
  int known = 0;
  for (double s2 : sigma_sq) {
    if (s2 > 0.0) {
      sum += 1.0 / s2;
      ++known;
    }
  }
  const double mean = known > 0 ? sum / known : 1.0;
  std::vector<double> w(sigma_sq.size());
  for (std::size_t i = 0; i < w.size(); ++i) w[i] = sigma_sq[i] > 0.0 ? 1.0 / sigma_sq[i] : mean;
  return w;
}

/// The attitude error (arcsec, sensor axes) of one model in one frame;
/// false when it answers for too few stars. Counts its dropped stars.
bool solve_model_frame(const SkyModel& model, const FrameStars& f, const Eigen::Matrix3d& c_true, int min_stars,
                       SkyModelSeries& series, Eigen::Vector3d& err) {
  std::vector<Eigen::Vector3d> body, refs;
  std::vector<double> sigma_sq;
  for (std::size_t i = 0; i < f.centroids.size(); ++i) {
    Eigen::Vector3d l;
    const double x = f.centroids[i].x(), y = f.centroids[i].y();
    if (!(model.star_vector(x, y, l) && l.allFinite())) {
      ++series.stars_dropped;
      continue;
    }
    body.push_back(l);
    refs.push_back(f.refs[i]);
    double sx = 0.0, sy = 0.0;
    const bool has = model.star_sigma && model.star_sigma(x, y, sx, sy);
    sigma_sq.push_back(has ? 0.5 * (sx * sx + sy * sy) : 0.0);
  }
  if (static_cast<int>(body.size()) < std::max(2, min_stars)) return false;
  const std::vector<double> w = model.star_sigma ? star_weights(sigma_sq) : std::vector<double>{};
  err = attitude_error_sensor_axes(solve_attitude_svd(body, refs, w), c_true) * kArcsecPerRad;
  return true;
}

/// Every model's error in one frame; false (nothing recorded) when any
/// model cannot solve it, so that all models are compared on the same frames.
bool solve_frame(const std::vector<SkyModel>& models, const FrameStars& f, const Eigen::Matrix3d& c_true,
                 int min_stars, SkyTestResult& res) {
  std::vector<Eigen::Vector3d> errs(models.size());
  for (std::size_t k = 0; k < models.size(); ++k) {
    if (!solve_model_frame(models[k], f, c_true, min_stars, res.models[k], errs[k])) return false;
  }
  for (std::size_t k = 0; k < models.size(); ++k) {
    res.models[k].err_x_arcsec.push_back(errs[k].x());
    res.models[k].err_y_arcsec.push_back(errs[k].y());
    res.models[k].err_z_arcsec.push_back(errs[k].z());
  }
  return true;
}

void summarise_series(SkyTestResult& res) {
  for (auto& m : res.models) {
    m.trend_x_arcsec = moving_average_trend(res.time_s, m.err_x_arcsec, res.options.trend_window_s);
    m.trend_y_arcsec = moving_average_trend(res.time_s, m.err_y_arcsec, res.options.trend_window_s);
    m.total_x_3sigma_arcsec = 3.0 * std_of(m.err_x_arcsec);
    m.total_y_3sigma_arcsec = 3.0 * std_of(m.err_y_arcsec);
    m.lsfe_x_arcsec = 3.0 * std_of(m.trend_x_arcsec);
    m.lsfe_y_arcsec = 3.0 * std_of(m.trend_y_arcsec);
    m.mean_x_arcsec = mean_of(m.err_x_arcsec);
    m.mean_y_arcsec = mean_of(m.err_y_arcsec);
    for (double e : m.err_x_arcsec) m.total_x_max_arcsec = std::max(m.total_x_max_arcsec, std::fabs(e - m.mean_x_arcsec));
    for (double e : m.err_y_arcsec) m.total_y_max_arcsec = std::max(m.total_y_max_arcsec, std::fabs(e - m.mean_y_arcsec));
  }
}

/// The frames of the run: observe, record the trail, solve every model.
void fly_frames(const SkyObserver& obs, const SkyMotion& motion, const std::vector<SkyModel>& models,
                std::mt19937_64& rng, std::normal_distribution<double>& gauss, SkyTestResult& res) {
  const SkyTestOptions& opt = res.options;
  FrameStars f;
  std::set<int> seen;
  long star_sum = 0;
  res.min_stars_per_frame = 1 << 30;
  for (int fr = 0; fr < opt.frames; ++fr) {
    const double t = fr * opt.period_s;
    const Eigen::Matrix3d c = motion.at(t);
    obs.observe(c, rng, gauss, f);
    const int n = static_cast<int>(f.refs.size());
    if (fr % res.trail_stride == 0)
      for (int i = 0; i < n; ++i) {
        const auto& p = f.centroids[static_cast<std::size_t>(i)];
        res.trails.push_back({f.ids[static_cast<std::size_t>(i)], fr, static_cast<float>(p.x()), static_cast<float>(p.y())});
      }
    if (n < opt.min_stars) {
      ++res.frames_skipped;
      continue;
    }
    // A frame with enough stars counts in the star statistics even when a
    // model cannot solve it.
    seen.insert(f.ids.begin(), f.ids.end());
    res.min_stars_per_frame = std::min(res.min_stars_per_frame, n);
    res.max_stars_per_frame = std::max(res.max_stars_per_frame, n);
    if (!solve_frame(models, f, c, opt.min_stars, res)) {
      ++res.frames_skipped;
      continue;
    }
    star_sum += n;
    res.time_s.push_back(t);
    ++res.frames_solved;
  }
  if (res.frames_solved < 2) throw std::runtime_error("sky test: fewer than 2 frames could be solved");
  if (res.min_stars_per_frame == (1 << 30)) res.min_stars_per_frame = 0;
  res.mean_stars_per_frame = static_cast<double>(star_sum) / res.frames_solved;
  res.distinct_stars = static_cast<int>(seen.size());
}

}  // namespace

SkyTestResult run_sky_test(const SensorModel& sensor, const std::vector<SkyModel>& models,
                           const SkyTestOptions& opt) {
  check_sky_inputs(sensor, models, opt);
  const double f = sensor.intrinsics.f_px;
  SkyTestResult res;
  res.options = opt;
  const double wx = 2.0 * std::atan(0.5 * sensor.width_px / f);
  const double wy = 2.0 * std::atan(0.5 * sensor.height_px / f);
  const SyntheticSky sky = synthetic_sky(opt.mean_stars, rectangular_fov_solid_angle(wx, wy), opt.seed);
  res.limiting_magnitude = sky.limiting_magnitude;
  res.catalogue_stars = sky.stars.size();

  std::mt19937_64 rng(opt.seed ^ 0x5eedc0ffee1234ULL);
  std::normal_distribution<double> gauss(0.0, 1.0);
  const SkyMotion motion = sky_motion(opt, rng, gauss);
  res.drift_rate_arcsec_per_s = motion.omega * kArcsecPerRad;
  const double half_diag = std::atan(std::hypot(0.5 * sensor.width_px, 0.5 * sensor.height_px) / f);
  const SkyObserver obs{sensor,
                        sky,
                        candidate_stars(sky, motion, half_diag),
                        std::cos(half_diag + 0.5 * kDegToRad),
                        sky.limiting_magnitude - 1.0,
                        -0.5 + opt.edge_margin_px,
                        sensor.width_px - 0.5 - opt.edge_margin_px,
                        -0.5 + opt.edge_margin_px,
                        sensor.height_px - 0.5 - opt.edge_margin_px,
                        opt.magnitude_noise};
  res.models.resize(models.size());
  for (std::size_t k = 0; k < models.size(); ++k) res.models[k].name = models[k].name;
  res.trail_stride = std::max(1, opt.frames / 600);
  fly_frames(obs, motion, models, rng, gauss, res);
  summarise_series(res);
  return res;
}

}  // namespace starcal::ground
