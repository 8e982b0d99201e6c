// A simulated star tracker on a two-axis turntable: the sensor's pinhole and
// alignment (the paper's eqs. 1-4), a distortion field that is NOT axisymmetric, the
// centroider's pixel-phase bias (S-curve, named in the paper's conclusion) and
// per-frame noise; and, for thermal-vacuum campaigns, optics that follow the
// sensor temperature (ThermalLaw). Used by `starcal simulate`, `demo`, the
// tests and the sky-test simulator, which reuses project().
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "starcal/ground/core/calibration_model.hpp"
#include "starcal/ground/io/turntable_rows.hpp"

namespace starcal::ground {

/// A smooth local distortion component, a few degrees wide (beyond cubic:
/// what a global polynomial cannot follow and the zone cells can).
struct GaussianBump {
  double u = 0.0, v = 0.0;  ///< centre, normalised image coords (tan of field angle)
  double width = 0.05;      ///< 1-sigma width, same units (0.05 ~ 2.9 deg)
  double ax_px = 0.0, ay_px = 0.0;  ///< peak displacement, pixels
};

/// The lens/detector distortion, applied to the ideal image point. With
/// u = (x_ideal - x0)/f, v = (y_ideal - y0)/f, r² = u² + v²:
///   radial:      f·(u,v)·(k1 r² + k2 r⁴)
///   decentering: f·(2 p1 u v + p2 (r² + 2u²),  p1 (r² + 2v²) + 2 p2 u v)
///   sensor tilt: f·(s1 r², s2 r²)        (thin-prism form of a tilted detector)
///   bumps:       Σ a·exp(-|(u,v)-c|²/(2 w²))
/// then the centroider's S-curve x += sx·sin(2π x), y += sy·sin(2π y) (zero at
/// pixel centres and edges), then per-frame Gaussian noise.
struct DistortionParams {
  double k1 = 0.0, k2 = 0.0;
  double p1 = 0.0, p2 = 0.0;
  double s1 = 0.0, s2 = 0.0;
  std::vector<GaussianBump> bumps;
  double scurve_x_px = 0.0, scurve_y_px = 0.0;
  double noise_px = 0.0;  ///< per-frame centroid noise, 1 sigma, each axis
  /// > 0: the noise depends on the field position (a wide-field tracker's
  /// PSF widens off axis), growing linearly in rho2 = r² / (half detector
  /// diagonal)², r from the principal point, from noise_px on axis to this
  /// in the corners (centroid_noise_px). 0: noise_px everywhere.
  double noise_corner_px = 0.0;
};

/// A physically sampled centroid (preset "physical"): the centroider takes
/// the centre of gravity of a window_px × window_px window (centred on the
/// pixel nearest the star) of a Gaussian PSF integrated over square pixels,
/// at the TRUE (distorted) image position. The PSF's sigma grows linearly
/// with rho2 = r² / (half detector diagonal)², r measured from the principal
/// point: sigma_axis_px on axis, sigma_corner_px in the corners (defocus and
/// field curvature widen it off axis). The bias this gives repeats every
/// pixel; it replaces the sine S-curve of DistortionParams.
struct SampledPsf {
  bool enabled = false;
  double sigma_axis_px = 0.55;
  double sigma_corner_px = 0.80;
  int window_px = 3;  ///< odd
};

/// How the optics follow the sensor temperature T (preset "thermal"): the
/// lens barrel and mount lengthen the focal length, move the principal point
/// and change the radial distortion. With dT = T - reference_c:
///   f(T)  = f  · (1 + f_ppm_per_c · 1e-6 · dT)
///   x0(T) = x0 + x0_px_per_c · dT,   y0(T) = y0 + y0_px_per_c · dT
///   k1(T) = k1 · (1 + k1_fraction_per_c · dT)
/// where f, x0, y0, k1 are the sensor's (its values at reference_c). The
/// rest (k2, decentering, tilt, bumps, S-curve or PSF, noise, alignment) does
/// not change: the tracker stays on one mount through the thermal cycle.
/// The default coefficients are those of the simulated tracker published
/// with an independent implementation of temperature-dependent calibration.
struct ThermalLaw {
  bool enabled = false;
  double reference_c = 20.0;
  double f_ppm_per_c = 25.0;
  double x0_px_per_c = 0.04;
  double y0_px_per_c = -0.03;
  double k1_fraction_per_c = 0.004;
};

/// The sensor: detector, pinhole (pixels; pixel centres at integers, origin at
/// the top-left pixel's centre, detector centre at (w-1)/2), alignment,
/// distortion, and (when enabled) how the optics follow the temperature; the
/// intrinsics and distortion are then those at thermal.reference_c.
struct SensorModel {
  int width_px = 1024;
  int height_px = 1024;
  double pitch_mm = 0.015;
  Intrinsics intrinsics;
  Alignment alignment;
  DistortionParams distortion;
  SampledPsf psf;
  ThermalLaw thermal;
};

/// The sensor as it is at `temperature_c` (ThermalLaw applied; the result's
/// law is disabled, since its optics are those of one temperature). A sensor
/// without a law is the same at every temperature and is returned as it is.
SensorModel sensor_at_temperature(const SensorModel& s, double temperature_c);

/// PSF sigma (pixels) of a sampled-PSF sensor at a true image point.
double psf_sigma_px(const SensorModel& s, const Eigen::Vector2d& true_px);

/// The centroider's pixel-phase bias (measured − true, pixels) at a true
/// (distorted) image point: the sine S-curve of DistortionParams, or the
/// sampled PSF's windowed centre of gravity when s.psf.enabled.
Eigen::Vector2d centroid_bias(const SensorModel& s, const Eigen::Vector2d& true_px);

/// Distortion displacement (pixels) at an ideal image point; no S-curve, no noise.
Eigen::Vector2d lens_distortion(const SensorModel& s, const Eigen::Vector2d& ideal_px);

/// Centroid (without noise) of a star whose direction in the SENSOR frame is w:
/// pinhole, lens distortion, and (when asked) the centroider's S-curve.
Eigen::Vector2d project(const SensorModel& s, const Eigen::Vector3d& direction_in_sensor_frame,
                        bool with_pixel_phase_bias = true);

/// The same for a turntable pose (degrees): w = A·v(az, el).
Eigen::Vector2d project_turntable(const SensorModel& s, double azimuth_deg, double elevation_deg,
                                  bool with_pixel_phase_bias = true);

/// What to simulate. Defaults are the paper's campaign.
struct SimulationConfig {
  std::string preset = "paper";
  std::uint64_t seed = 1;
  int lattice = 10;               ///< nodes per axis
  double half_field_deg = 9.0;    ///< lattice spans ±half_field in az and el
  int frames = 20;                ///< frames per node, and per validation point
  int validation_points = 200;
  /// Faults: (node index az*lattice+el, frame index) of 5-px outlier frames,
  /// and node indices left out of the campaign.
  std::vector<std::pair<int, int>> outlier_frames;
  double outlier_px = 5.0;
  std::vector<int> missing_nodes;
  /// Thermal campaigns (simulate_thermal): plateau and validation
  /// temperatures, whole °C, and the half-width of the uniform jitter of
  /// each row's temperature about its nominal one (a chamber holds a
  /// plateau to a few tenths of a degree).
  std::vector<int> plateau_c;
  std::vector<int> validation_c;
  double temperature_jitter_c = 0.3;
};

/// Everything a simulation produced.
struct SimulatedCampaign {
  SensorModel sensor;
  SimulationConfig config;
  std::vector<TurntableRow> campaign;    ///< one row per frame
  std::vector<TurntableRow> validation;  ///< one row per point (mean of `frames` frames)
  std::vector<Eigen::Vector3d> validation_true_direction;  ///< sensor frame, unit
};

/// The named presets: "paper" (default), "wide30", "faults", "misaligned",
/// "ideal" / "noise_only" (paper geometry without distortion and S-curve;
/// without or with noise) for tests, "physical" (paper optics and noise,
/// the centroid from a sampled PSF, SampledPsf, instead of the sine S-curve),
/// "field_noise" (the paper preset with a field-dependent noise, 0.02 px on
/// axis to 0.20 px in the corners: for star weights),
/// and "thermal" (the paper preset's sensor at 20 °C with the default
/// ThermalLaw; simulate_thermal() writes its plateau campaigns; simulate()
/// gives the sensor at its reference temperature), and "orbit" (the paper
/// preset's sensor and campaign before launch; orbit_simulator.hpp takes it
/// on orbit with changed optics). Throws
/// std::invalid_argument on an unknown name.
SensorModel preset_sensor(std::string_view preset);
/// The per-frame centroid noise (1σ, each axis) of the sensor at the image
/// point p: noise_px, or with noise_corner_px the field-dependent noise.
double centroid_noise_px(const SensorModel& sensor, const Eigen::Vector2d& p);
SimulationConfig preset_config(std::string_view preset);
std::vector<std::string> preset_names();

/// Runs the simulation, deterministic given config.seed. Throws if a centroid
/// falls off the detector.
SimulatedCampaign simulate(const SensorModel& sensor, const SimulationConfig& config);

/// Temperatures of a thermal campaign: at most this many in each list, each
/// in [kMinThermalTemperatureC, kMaxThermalTemperatureC], two of one list at
/// least kMinPlateauSeparationC apart (the fitter groups rows into plateaus
/// that far apart), and the row jitter at most kMaxTemperatureJitterC (a
/// plateau's rows then span at most 2 °C, the spread the fitter accepts).
inline constexpr std::size_t kMaxThermalTemperatures = 16;
inline constexpr int kMinThermalTemperatureC = -100;
inline constexpr int kMaxThermalTemperatureC = 150;
inline constexpr int kMinPlateauSeparationC = 5;
inline constexpr double kMaxTemperatureJitterC = 1.0;

/// A thermal-vacuum campaign: one turntable campaign per plateau
/// temperature (config.plateau_c, the lattice, frames and faults of config)
/// and config.validation_points validation points at each validation
/// temperature. Every row carries its temperature (nominal + uniform jitter
/// in ±config.temperature_jitter_c) and its centroid is that of the sensor
/// at exactly that temperature. Each plateau and each validation
/// temperature has its own random stream, chosen by the seed and the
/// temperature, so adding a temperature leaves the others' rows unchanged.
struct ThermalSimulation {
  SensorModel sensor;  ///< at its reference temperature, with its law
  SimulationConfig config;
  std::vector<int> plateau_c;                       ///< ascending
  std::vector<std::vector<TurntableRow>> plateaus;  ///< [plateau] one row per frame
  std::vector<int> validation_c;                    ///< ascending
  /// Every validation temperature in turn (ascending), validation_points rows
  /// each, one per point (mean of `frames` frames at one temperature).
  std::vector<TurntableRow> validation;
  std::vector<int> validation_nominal_c;                   ///< per validation row
  std::vector<Eigen::Vector3d> validation_true_direction;  ///< per validation row, sensor frame, unit
};

/// Runs the thermal campaign, deterministic given config.seed. Throws
/// std::invalid_argument when the sensor has no thermal law or the
/// temperatures or the jitter break the limits above (saying which), and
/// std::runtime_error if a centroid falls off the detector.
ThermalSimulation simulate_thermal(const SensorModel& sensor, const SimulationConfig& config);

/// The file of the campaign at one plateau: "campaign_" + 'm' (below zero)
/// or 'p' + at least two digits of |T| + "c.csv": campaign_m20c.csv,
/// campaign_p00c.csv, campaign_p60c.csv, campaign_p100c.csv.
std::string thermal_campaign_file_name(int temperature_c);

/// The truth of a thermal simulation: truth_json's keys for the sensor at
/// its reference temperature, plus "thermal" (the law, the jitter, and f, x0,
/// y0, k1 at every plateau and validation temperature, with the files and
/// row counts), and the validation rows' temperatures beside their true
/// directions.
nlohmann::json thermal_truth_json(const ThermalSimulation& sim);

/// A sub-pixel turntable scan (for the S-curve compensation): at each site
/// the turntable steps the star by about step_px on each axis, steps × steps
/// positions starting at the site's pose, `frames` frames per position.
struct ScanConfig {
  /// Site poses (azimuth, elevation), degrees. Empty: the centre and the four
  /// diagonal sites at 2/3 of the campaign's half field.
  std::vector<std::pair<double, double>> sites;
  int steps = 12;
  double step_px = 1.0 / 12.0;
  int frames = 10;
};

struct SimulatedScan {
  ScanConfig config;  ///< sites filled in
  std::vector<TurntableRow> rows;  ///< one row per frame
};

/// The scan of `sensor` (same centroider and noise as the campaign, its own
/// random stream: the campaign and validation set do not change). Throws if
/// a centroid falls off the detector.
SimulatedScan simulate_scan(const SensorModel& sensor, const SimulationConfig& config, ScanConfig scan);

/// The S-curve truth at each scan site, for comparison with a fit: per axis
/// the measured sub-pixel phase and the correction (true − measured, px) at
/// `samples` true phases k/samples, with the PSF sigma at the site.
nlohmann::json scan_truth_json(const SensorModel& sensor, const SimulatedScan& scan, int samples = 24);

/// The truth beside the data (intrinsics, alignment, distortion, per-validation-row direction).
nlohmann::json truth_json(const SimulatedCampaign& sim);

}  // namespace starcal::ground
