// The simulated sky test (see sky_test.hpp).
#include "starcal/ground/sky/sky_test.hpp"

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

SkyTestResult run_sky_test(const SensorModel& sensor, const std::vector<SkyModel>& models,
                           const SkyTestOptions& opt) {
  if (opt.frames < 2) throw std::invalid_argument("sky test: at least 2 frames are needed");
  if (!(opt.period_s > 0.0)) throw std::invalid_argument("sky test: the frame period must be positive");
  if (!(opt.mean_stars > 0.0)) throw std::invalid_argument("sky test: the mean star count must be positive");
  if (!(opt.drift_rate_deg_per_s >= 0.0)) throw std::invalid_argument("sky test: the drift rate must be non-negative");
  if (!(opt.trend_window_s >= 0.0)) throw std::invalid_argument("sky test: the trend window must be non-negative");
  if (models.empty()) throw std::invalid_argument("sky test: no model to test");
  const double f = sensor.intrinsics.f_px;
  if (!(f > 0.0)) throw std::invalid_argument("sky test: the sensor's focal length must be positive");

  SkyTestResult res;
  res.options = opt;
  const double wx = 2.0 * std::atan(0.5 * sensor.width_px / f);
  const double wy = 2.0 * std::atan(0.5 * sensor.height_px / f);
  const SyntheticSky sky = synthetic_sky(opt.mean_stars, rectangular_fov_solid_angle(wx, wy), opt.seed);
  res.limiting_magnitude = sky.limiting_magnitude;
  res.catalogue_stars = sky.stars.size();
  const double m_ref = sky.limiting_magnitude - 1.0;

  // Attitude: random C0, then a rotation about a fixed sensor-frame axis.
  std::mt19937_64 rng(opt.seed ^ 0x5eedc0ffee1234ULL);
  std::normal_distribution<double> gauss(0.0, 1.0);
  Eigen::Quaterniond q0(gauss(rng), gauss(rng), gauss(rng), gauss(rng));
  q0.normalize();
  const Eigen::Matrix3d C0 = q0.toRotationMatrix();
  const double psi = opt.drift_axis_deg * kDegToRad;
  const Eigen::Vector3d axis(std::cos(psi), std::sin(psi), 0.0);
  const double duration = opt.frames * opt.period_s;
  const double omega = opt.drift_rate_deg_per_s * kDegToRad;
  const double drift_total = omega * duration;
  res.drift_rate_arcsec_per_s = omega * kArcsecPerRad;
  auto attitude = [&](double t) -> Eigen::Matrix3d {
    return Eigen::AngleAxisd(omega * t, axis).toRotationMatrix() * C0;
  };

  // Candidate stars: those that come within the field's corner radius (plus
  // margin) of the boresight at some time of the run.
  const double half_diag = std::atan(std::hypot(0.5 * sensor.width_px, 0.5 * sensor.height_px) / f);
  const double reach = half_diag + 0.5 * drift_total + 1.0 * kDegToRad;
  const Eigen::Vector3d bore_mid = attitude(0.5 * duration).transpose() * Eigen::Vector3d::UnitZ();
  std::vector<int> candidates;
  for (std::size_t i = 0; i < sky.stars.size(); ++i)
    if (sky.stars[i].direction.dot(bore_mid) > std::cos(reach)) candidates.push_back(static_cast<int>(i));
  const double cos_field = std::cos(half_diag + 0.5 * kDegToRad);

  res.models.resize(models.size());
  for (std::size_t k = 0; k < models.size(); ++k) res.models[k].name = models[k].name;
  res.trail_stride = std::max(1, opt.frames / 600);

  std::vector<Eigen::Vector3d> refs, body;
  std::vector<Eigen::Vector2d> centroids;
  std::vector<int> ids;
  std::set<int> seen;
  long star_sum = 0;
  res.min_stars_per_frame = 1 << 30;
  const double lo_x = -0.5 + opt.edge_margin_px, hi_x = sensor.width_px - 0.5 - opt.edge_margin_px;
  const double lo_y = -0.5 + opt.edge_margin_px, hi_y = sensor.height_px - 0.5 - opt.edge_margin_px;
  const double noise = sensor.distortion.noise_px;

  for (int fr = 0; fr < opt.frames; ++fr) {
    const double t = fr * opt.period_s;
    const Eigen::Matrix3d C = attitude(t);
    refs.clear();
    centroids.clear();
    ids.clear();
    for (int idx : candidates) {
      const auto& s = sky.stars[static_cast<std::size_t>(idx)];
      const Eigen::Vector3d w = C * s.direction;
      if (w.z() < cos_field) continue;
      Eigen::Vector2d p = project(sensor, w, true);
      if (!(p.x() >= lo_x && p.x() <= hi_x && p.y() >= lo_y && p.y() <= hi_y)) continue;
      const double sigma = opt.magnitude_noise ? noise * std::pow(10.0, 0.2 * (s.magnitude - m_ref)) : noise;
      p += sigma * Eigen::Vector2d(gauss(rng), gauss(rng));
      refs.push_back(s.direction);
      centroids.push_back(p);
      ids.push_back(idx);
    }
    const int n = static_cast<int>(refs.size());
    if (fr % res.trail_stride == 0)
      for (int i = 0; i < n; ++i)
        res.trails.push_back({ids[static_cast<std::size_t>(i)], fr, static_cast<float>(centroids[static_cast<std::size_t>(i)].x()),
                              static_cast<float>(centroids[static_cast<std::size_t>(i)].y())});
    if (n < opt.min_stars) {
      ++res.frames_skipped;
      continue;
    }
    seen.insert(ids.begin(), ids.end());
    star_sum += n;
    res.min_stars_per_frame = std::min(res.min_stars_per_frame, n);
    res.max_stars_per_frame = std::max(res.max_stars_per_frame, n);
    // Every model must give an answer in this frame for the frame to count,
    // so that all models are compared on the same frames.
    std::vector<Eigen::Vector3d> errs(models.size());
    bool ok = true;
    for (std::size_t k = 0; k < models.size() && ok; ++k) {
      body.clear();
      std::vector<Eigen::Vector3d> used_refs;
      for (int i = 0; i < n; ++i) {
        Eigen::Vector3d L;
        if (models[k].star_vector(centroids[static_cast<std::size_t>(i)].x(), centroids[static_cast<std::size_t>(i)].y(), L) &&
            L.allFinite()) {
          body.push_back(L);
          used_refs.push_back(refs[static_cast<std::size_t>(i)]);
        } else {
          ++res.models[k].stars_dropped;
        }
      }
      if (static_cast<int>(body.size()) < std::max(2, opt.min_stars)) {
        ok = false;
        break;
      }
      const Eigen::Matrix3d Cest = solve_attitude_svd(body, used_refs);
      errs[k] = attitude_error_sensor_axes(Cest, C) * kArcsecPerRad;
    }
    if (!ok) {
      ++res.frames_skipped;
      star_sum -= n;
      continue;
    }
    res.time_s.push_back(t);
    ++res.frames_solved;
    for (std::size_t k = 0; k < models.size(); ++k) {
      res.models[k].err_x_arcsec.push_back(errs[k].x());
      res.models[k].err_y_arcsec.push_back(errs[k].y());
      res.models[k].err_z_arcsec.push_back(errs[k].z());
    }
  }
  if (res.frames_solved < 2) throw std::runtime_error("sky test: fewer than 2 frames could be solved");
  if (res.min_stars_per_frame == (1 << 30)) res.min_stars_per_frame = 0;
  res.mean_stars_per_frame = static_cast<double>(star_sum) / res.frames_solved;
  res.distinct_stars = static_cast<int>(seen.size());

  for (auto& m : res.models) {
    m.trend_x_arcsec = moving_average_trend(res.time_s, m.err_x_arcsec, opt.trend_window_s);
    m.trend_y_arcsec = moving_average_trend(res.time_s, m.err_y_arcsec, opt.trend_window_s);
    m.total_x_3sigma_arcsec = 3.0 * std_of(m.err_x_arcsec);
    m.total_y_3sigma_arcsec = 3.0 * std_of(m.err_y_arcsec);
    m.lsfe_x_arcsec = 3.0 * std_of(m.trend_x_arcsec);
    m.lsfe_y_arcsec = 3.0 * std_of(m.trend_y_arcsec);
    m.mean_x_arcsec = mean_of(m.err_x_arcsec);
    m.mean_y_arcsec = mean_of(m.err_y_arcsec);
  }
  return res;
}

}  // namespace starcal::ground
