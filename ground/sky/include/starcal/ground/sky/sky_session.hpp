// The sky test of the paper's §2.2 on the simulated sensor: a staring tracker, a sky
// that drifts across its field, centroids from the sensor's TRUE distortion,
// S-curve and per-frame noise, each model's star vectors, the attitude solved
// per frame, and the low-frequency part of the attitude error.
//
// Geometry. The catalogue (sky_catalog.hpp) is inertial. The sensor frame's
// attitude is C(t) = R_a(ω t)·C0 (b = C r): C0 points the boresight at a
// random sky direction, and the sky rotates about an axis a that lies in the
// sensor's x–y plane at `drift_axis_deg` from the x axis, so stars trail
// across the field perpendicular to a, at ω = `drift_rate_deg_per_s`. The
// default is the orbital rate of a 99-minute low Earth orbit (360°/5940 s =
// 0.0606°/s, an Earth-pointing platform): a star crosses the 20° field in
// about 330 s (1000 frames), the paper's 12 000-frame run sweeps 240° of sky
// and about 300 distinct stars, so the low-frequency statistics rest on many
// independent star configurations. (A ground tracker staring at the
// celestial equator drifts 15″/s, only 16.5° over the run: every LSFE figure
// would then rest on the ~50 stars of one strip of sky; `--drift-deg-per-s
// 0.00418` reproduces that.) A star is measured in a frame when its true
// centroid lies on the detector at least `edge_margin_px` from the edge.
//
// Centroids. project(sensor, C(t) r) — pinhole, lens distortion, S-curve —
// plus Gaussian noise of σ = noise_px·10^(0.2 (m − m_ref)) per axis (photon
// noise), m_ref = m_lim − 1, noise_px the sensor's calibration noise at the
// star's place (centroid_noise_px: field-dependent with noise_corner_px).
// Each model turns a centroid into a star vector in its fitted sensor frame;
// the attitude (SVD Wahba) compares to C(t), giving θx, θy, θz about the
// sensor axes per frame.
//
// Low-frequency error. The trend of θx, θy over a centred `trend_window_s`
// moving average (sky_trend.hpp); the simulated LSFE is 3·std(trend) (its mean,
// a constant boresight offset between the fitted and the true frame, is not
// low-frequency error and is removed). The estimate it is compared with is the
// calibration's validation 3σ divided by √N, N = the mean stars per frame.
//
// Weights. The attitude of a model is solved with equal weights, or, when
// the model gives a σ per star (SkyModel::star_sigma, e.g. a table's star
// weights, flight/weighted_corrector.hpp), with w = 1/σ², σ² = (σx² + σy²)/2.
#pragma once

#include <Eigen/Core>

#include <cstdint>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "starcal/ground/sim/simulator.hpp"
#include "starcal/ground/sky/sky_catalog.hpp"

namespace starcal::ground {

struct SkyTestOptions {
  int frames = 12000;
  double period_s = 0.33;
  double mean_stars = 18.0;       ///< expected stars per frame (sets the limiting magnitude)
  double drift_rate_deg_per_s = 360.0 / 5940.0;  ///< sky rotation rate (default: LEO orbit rate)
  double drift_axis_deg = 30.0;   ///< rotation axis in the sensor x–y plane, from x
  double trend_window_s = 15.0;
  double edge_margin_px = 5.0;
  bool magnitude_noise = true;    ///< σ grows with magnitude (else noise_px for every star)
  int min_stars = 3;              ///< frames with fewer stars are skipped (counted)
  std::uint64_t seed = 7;
};

/// Turns a measured centroid into a unit star vector in the model's sensor
/// frame; returns false when the model has no answer (the star is dropped
/// for that model in that frame).
using StarVectorFn = std::function<bool(double x_px, double y_px, Eigen::Vector3d& vector)>;

/// The 1σ error (arcsec, per sensor axis) of the star vector a model gives
/// for a centroid; false when the model has none for it (the star then
/// weighs as the frame's mean weight).
using StarSigmaFn = std::function<bool(double x_px, double y_px, double& sigma_x_arcsec, double& sigma_y_arcsec)>;

struct SkyModel {
  SkyModel(std::string n, StarVectorFn v, StarSigmaFn s = {})
      : name(std::move(n)), star_vector(std::move(v)), star_sigma(std::move(s)) {}
  std::string name;
  StarVectorFn star_vector;
  StarSigmaFn star_sigma;  ///< empty: every star weighs the same
};

struct SkyModelSeries {
  std::string name;
  std::vector<double> err_x_arcsec, err_y_arcsec, err_z_arcsec;  ///< per solved frame
  std::vector<double> trend_x_arcsec, trend_y_arcsec;
  double total_x_3sigma_arcsec = 0.0, total_y_3sigma_arcsec = 0.0;  ///< 3σ of the total error
  double lsfe_x_arcsec = 0.0, lsfe_y_arcsec = 0.0;                  ///< 3σ of the trend
  double mean_x_arcsec = 0.0, mean_y_arcsec = 0.0;                  ///< removed constant offset
  double total_x_max_arcsec = 0.0, total_y_max_arcsec = 0.0;        ///< largest |error − offset| (beside the 3σ)
  long stars_dropped = 0;
};

/// One star trail sample (for the Fig. 5 plot): catalogue index, frame, centroid.
struct TrailPoint {
  int star = 0;
  int frame = 0;
  float x_px = 0.0f, y_px = 0.0f;
};

struct SkyTestResult {
  SkyTestOptions options;
  double limiting_magnitude = 0.0;
  std::size_t catalogue_stars = 0;
  double mean_stars_per_frame = 0.0;
  int min_stars_per_frame = 0, max_stars_per_frame = 0;
  int frames_solved = 0, frames_skipped = 0;
  int distinct_stars = 0;
  std::vector<double> time_s;  ///< per solved frame
  std::vector<SkyModelSeries> models;
  std::vector<TrailPoint> trails;  ///< every `trail_stride`-th frame
  int trail_stride = 1;
  double drift_rate_arcsec_per_s = 0.0;
};

/// Runs the sky test of `sensor` (truth) against the given models.
SkyTestResult run_sky_test(const SensorModel& sensor, const std::vector<SkyModel>& models,
                           const SkyTestOptions& options);

}  // namespace starcal::ground
