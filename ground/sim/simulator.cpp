#include "starcal/ground/sim/simulator.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>

#include "rng.hpp"
#include "starcal/ground/core/geometry.hpp"

namespace starcal::ground {

using sim_detail::Rng;

namespace {

SensorModel paper_geometry() {
  SensorModel s;
  s.width_px = 1024;
  s.height_px = 1024;
  s.pitch_mm = 0.015;
  const double centre = (s.width_px - 1) / 2.0;
  s.intrinsics.f_px = 43.4421 / s.pitch_mm;
  s.intrinsics.x0_px = centre + 0.0748 / s.pitch_mm;
  s.intrinsics.y0_px = (s.height_px - 1) / 2.0 + 0.4091 / s.pitch_mm;
  s.alignment = {0.0090, -0.0013, 0.0176};
  return s;
}

DistortionParams paper_distortion() {
  // Tuned (tests/ground/fit/test_paper_figures.cpp) so that the validation figures
  // land near the paper's Table 1: the zone division's 7.3/8.6" come mostly from
  // the S-curve and the noise (no model can follow a 1-px-period bias); the
  // bumps are what the cubic polynomial misses and the cells follow.
  DistortionParams d;
  d.k1 = 0.075;
  d.k2 = 0.3;
  d.p1 = 0.0016;
  d.p2 = -0.0011;
  d.s1 = 0.0035;
  d.s2 = -0.0028;
  d.bumps = {
      {0.085, -0.060, 0.040, 0.230, -0.1015},
      {-0.075, 0.070, 0.045, -0.184, -0.1595},
      {-0.020, -0.095, 0.040, 0.138, 0.174},
      {0.040, 0.100, 0.035, -0.207, 0.087},
      {-0.110, -0.030, 0.035, 0.161, 0.116},
  };
  d.scurve_x_px = 0.042;
  d.scurve_y_px = 0.036;
  d.noise_px = 0.05;
  return d;
}

}  // namespace

double centroid_noise_px(const SensorModel& sensor, const Eigen::Vector2d& p) {
  const DistortionParams& d = sensor.distortion;
  if (!(d.noise_corner_px > 0.0)) return d.noise_px;
  const double hx = 0.5 * sensor.width_px, hy = 0.5 * sensor.height_px;
  const double dx = p.x() - sensor.intrinsics.x0_px, dy = p.y() - sensor.intrinsics.y0_px;
  const double rho2 = (dx * dx + dy * dy) / (hx * hx + hy * hy);
  return d.noise_px + (d.noise_corner_px - d.noise_px) * rho2;
}

std::vector<std::string> preset_names() {
  return {"paper", "wide30", "faults", "misaligned", "ideal", "noise_only", "physical", "thermal", "orbit", "field_noise"};
}

SensorModel sensor_at_temperature(const SensorModel& s, double temperature_c) {
  if (!s.thermal.enabled) return s;
  const ThermalLaw& law = s.thermal;
  const double dt = temperature_c - law.reference_c;
  SensorModel out = s;
  out.intrinsics.f_px = s.intrinsics.f_px * (1.0 + law.f_ppm_per_c * 1e-6 * dt);
  out.intrinsics.x0_px = s.intrinsics.x0_px + law.x0_px_per_c * dt;
  out.intrinsics.y0_px = s.intrinsics.y0_px + law.y0_px_per_c * dt;
  out.distortion.k1 = s.distortion.k1 * (1.0 + law.k1_fraction_per_c * dt);
  out.thermal.enabled = false;
  return out;
}

SensorModel preset_sensor(std::string_view preset) {
  SensorModel s = paper_geometry();
  s.distortion = paper_distortion();
  // "orbit": the paper sensor before launch (its turntable campaign);
  // orbit_simulator.hpp changes its optics for the sky frames.
  if (preset == "paper" || preset == "faults" || preset == "orbit") return s;
  if (preset == "thermal") {
    // The paper preset's sensor at 20 °C, its optics following ThermalLaw's
    // default coefficients (those of the simulated tracker published with an
    // independent implementation of temperature-dependent calibration).
    s.thermal.enabled = true;
    return s;
  }
  if (preset == "field_noise") {
    // The paper's sensor, its centroid noise growing from 0.02 px on axis to
    // 0.20 px in the corners: what per-star weights are for.
    s.distortion.noise_px = 0.02;
    s.distortion.noise_corner_px = 0.20;
    return s;
  }
  if (preset == "ideal" || preset == "noise_only") {
    s.distortion = DistortionParams{};
    if (preset == "noise_only") s.distortion.noise_px = 0.05;
    return s;
  }
  if (preset == "wide30") {
    // 30° field on the same detector: shorter focal length, stronger distortion.
    s.intrinsics.f_px = 26.0 / s.pitch_mm;
    DistortionParams& d = s.distortion;
    d.k1 = 0.35;
    d.k2 = 0.9;
    d.p1 *= 2.0;
    d.p2 *= 2.0;
    d.s1 *= 2.0;
    d.s2 *= 2.0;
    for (auto& b : d.bumps) {
      b.u *= 1.6;
      b.v *= 1.6;
      b.width *= 1.6;
      b.ax_px *= 1.5;
      b.ay_px *= 1.5;
    }
    return s;
  }
  if (preset == "physical") {
    // The paper's optics and noise; the centroid of a pixel-sampled Gaussian
    // PSF (SampledPsf defaults: sigma 0.55 px on axis to 0.80 px in the
    // corners, 3 x 3 window) instead of the sine S-curve.
    s.distortion.scurve_x_px = 0.0;
    s.distortion.scurve_y_px = 0.0;
    s.psf.enabled = true;
    return s;
  }
  if (preset == "misaligned") {
    // Large mounting error and a principal point far off the detector centre.
    s.alignment = {-0.020, -0.010, 0.080};
    s.intrinsics.x0_px = 511.5 + 30.0;
    s.intrinsics.y0_px = 511.5 - 25.0;
    return s;
  }
  throw std::invalid_argument("unknown preset '" + std::string(preset) +
                              "' (known: paper, wide30, faults, misaligned, ideal, noise_only, physical, thermal, orbit, field_noise)");
}

SimulationConfig preset_config(std::string_view preset) {
  (void)preset_sensor(preset);  // validates the name
  SimulationConfig c;
  c.preset = std::string(preset);
  if (preset == "wide30") {
    c.lattice = 12;
    c.half_field_deg = 14.5;
  }
  if (preset == "misaligned") c.half_field_deg = 8.0;
  if (preset == "thermal") {
    // A thermal-vacuum test: plateaus at the cold end, the reference and the
    // hot end; validation between them and at the reference.
    c.plateau_c = {-20, 20, 60};
    c.validation_c = {0, 20, 40};
  }
  if (preset == "faults") {
    // One outlier on a core node (spoils the pinhole fit if not clipped),
    // two elsewhere; two missing nodes, one of them on the rim.
    c.outlier_frames = {{4 * 10 + 5, 3}, {1 * 10 + 7, 11}, {8 * 10 + 2, 0}};
    c.missing_nodes = {7 * 10 + 2, 2 * 10 + 9};
  }
  return c;
}

Eigen::Vector2d lens_distortion(const SensorModel& s, const Eigen::Vector2d& ideal) {
  const auto& in = s.intrinsics;
  const auto& d = s.distortion;
  const double f = in.f_px;
  const double u = (ideal.x() - in.x0_px) / f;
  const double v = (ideal.y() - in.y0_px) / f;
  const double r2 = u * u + v * v;
  const double radial = d.k1 * r2 + d.k2 * r2 * r2;
  double dx = f * (u * radial + 2.0 * d.p1 * u * v + d.p2 * (r2 + 2.0 * u * u) + d.s1 * r2);
  double dy = f * (v * radial + d.p1 * (r2 + 2.0 * v * v) + 2.0 * d.p2 * u * v + d.s2 * r2);
  for (const auto& b : d.bumps) {
    const double q = ((u - b.u) * (u - b.u) + (v - b.v) * (v - b.v)) / (2.0 * b.width * b.width);
    const double g = std::exp(-q);
    dx += b.ax_px * g;
    dy += b.ay_px * g;
  }
  return {dx, dy};
}

double psf_sigma_px(const SensorModel& s, const Eigen::Vector2d& t) {
  const double hx = (s.width_px - 1) / 2.0, hy = (s.height_px - 1) / 2.0;
  const double dx = t.x() - s.intrinsics.x0_px, dy = t.y() - s.intrinsics.y0_px;
  const double rho2 = (dx * dx + dy * dy) / (hx * hx + hy * hy);
  return s.psf.sigma_axis_px + (s.psf.sigma_corner_px - s.psf.sigma_axis_px) * rho2;
}

namespace {

/// Windowed centre of gravity along one axis of a Gaussian integrated over
/// pixels [i - 1/2, i + 1/2]: the pixel sums of a separable PSF in a square
/// window factor, so each axis' centroid depends on that axis alone.
double windowed_centroid(double a, double sigma, int window) {
  const double centre = std::floor(a + 0.5);
  const double k = 1.0 / (std::sqrt(2.0) * sigma);
  const int half = window / 2;
  double sum = 0.0, moment = 0.0;
  for (int i = -half; i <= half; ++i) {
    const double c = centre + i;
    const double e = 0.5 * (std::erf((c + 0.5 - a) * k) - std::erf((c - 0.5 - a) * k));
    sum += e;
    moment += c * e;
  }
  return moment / sum;
}

}  // namespace

Eigen::Vector2d centroid_bias(const SensorModel& s, const Eigen::Vector2d& t) {
  if (s.psf.enabled) {
    const double sigma = psf_sigma_px(s, t);
    return {windowed_centroid(t.x(), sigma, s.psf.window_px) - t.x(),
            windowed_centroid(t.y(), sigma, s.psf.window_px) - t.y()};
  }
  return {s.distortion.scurve_x_px * std::sin(2.0 * kPi * t.x()), s.distortion.scurve_y_px * std::sin(2.0 * kPi * t.y())};
}

Eigen::Vector2d project(const SensorModel& s, const Eigen::Vector3d& w, bool with_pixel_phase_bias) {
  const Eigen::Vector2d ideal = pinhole_project(s.intrinsics, w);
  Eigen::Vector2d p = ideal + lens_distortion(s, ideal);
  if (with_pixel_phase_bias) p += centroid_bias(s, p);
  return p;
}

Eigen::Vector2d project_turntable(const SensorModel& s, double az_deg, double el_deg,
                                  bool with_pixel_phase_bias) {
  const Eigen::Vector3d w =
      alignment_matrix(s.alignment) * turntable_direction(az_deg * kDegToRad, el_deg * kDegToRad);
  return project(s, w, with_pixel_phase_bias);
}

namespace {

void check_config(const SimulationConfig& config) {
  if (config.lattice < 2) throw std::invalid_argument("simulate: lattice must be at least 2");
  if (config.frames < 1) throw std::invalid_argument("simulate: frames must be at least 1");
  if (config.validation_points < 0) throw std::invalid_argument("simulate: negative validation points");
}

void check_on_detector(const SensorModel& sensor, const Eigen::Vector2d& p, double az, double el) {
  if (!(p.x() >= -0.5 && p.x() < sensor.width_px - 0.5 && p.y() >= -0.5 && p.y() < sensor.height_px - 0.5)) {
    char buf[160];
    std::snprintf(buf, sizeof buf, "simulate: star at az %.4f el %.4f deg falls off the detector (%.1f, %.1f)", az,
                  el, p.x(), p.y());
    throw std::runtime_error(buf);
  }
}

/// The temperature of the rows of one plateau or validation set: nominal plus
/// a uniform jitter of half-width jitter_c, drawn per row from the set's stream.
struct RowTemperature {
  double nominal_c = 0.0;
  double jitter_c = 0.0;
};

/// The campaign over the lattice, one row per frame. Without a temperature
/// the rows are those simulate() always gave (same draws in the same order);
/// with one, each frame first draws its temperature and is projected by the
/// sensor at that temperature.
std::vector<TurntableRow> lattice_rows(const SensorModel& sensor, const SimulationConfig& config, Rng& rng,
                                       const RowTemperature* temperature) {
  std::vector<TurntableRow> rows;
  const SensorModel nominal = temperature ? sensor_at_temperature(sensor, temperature->nominal_c) : sensor;
  const int n = config.lattice;
  const double h = config.half_field_deg;
  for (int ia = 0; ia < n; ++ia) {
    const double az = -h + 2.0 * h * ia / (n - 1);
    for (int ie = 0; ie < n; ++ie) {
      const double el = -h + 2.0 * h * ie / (n - 1);
      const int node = ia * n + ie;
      const Eigen::Vector2d p = project_turntable(nominal, az, el);
      check_on_detector(sensor, p, az, el);
      const double noise = centroid_noise_px(sensor, p);
      bool missing = false;
      for (int m : config.missing_nodes) missing = missing || (m == node);
      for (int k = 0; k < config.frames; ++k) {
        Eigen::Vector2d centre = p;
        double t = std::numeric_limits<double>::quiet_NaN();
        if (temperature) {
          t = temperature->nominal_c + rng.uniform(-temperature->jitter_c, temperature->jitter_c);
          centre = project_turntable(sensor_at_temperature(sensor, t), az, el);
          check_on_detector(sensor, centre, az, el);
        }
        // Draw the noise even for missing nodes, so a fault leaves the rest unchanged.
        Eigen::Vector2d q = centre + Eigen::Vector2d(noise * rng.normal(), noise * rng.normal());
        for (const auto& [on, of] : config.outlier_frames) {
          if (on == node && of == k) q += Eigen::Vector2d(config.outlier_px, -0.6 * config.outlier_px);
        }
        if (!missing) rows.push_back({az, el, q.x(), q.y(), t});
      }
    }
  }
  return rows;
}

/// config.validation_points random poses, each the mean of `frames` frames,
/// appended to rows with the true direction in the sensor frame. With a
/// temperature, each point first draws its temperature (one for its frames).
void validation_rows(const SensorModel& sensor, const SimulationConfig& config, Rng& vrng,
                     const RowTemperature* temperature, std::vector<TurntableRow>& rows,
                     std::vector<Eigen::Vector3d>& true_direction) {
  const double h = config.half_field_deg;
  const Eigen::Matrix3d A = alignment_matrix(sensor.alignment);
  for (int k = 0; k < config.validation_points; ++k) {
    const double az = vrng.uniform(-h, h);
    const double el = vrng.uniform(-h, h);
    double t = std::numeric_limits<double>::quiet_NaN();
    if (temperature) t = temperature->nominal_c + vrng.uniform(-temperature->jitter_c, temperature->jitter_c);
    const Eigen::Vector3d w = A * turntable_direction(az * kDegToRad, el * kDegToRad);
    const Eigen::Vector2d p = temperature ? project(sensor_at_temperature(sensor, t), w) : project(sensor, w);
    check_on_detector(sensor, p, az, el);
    const double noise = centroid_noise_px(sensor, p);
    Eigen::Vector2d mean = Eigen::Vector2d::Zero();
    for (int f = 0; f < config.frames; ++f) {
      mean += p + Eigen::Vector2d(noise * vrng.normal(), noise * vrng.normal());
    }
    mean /= config.frames;
    rows.push_back({az, el, mean.x(), mean.y(), t});
    true_direction.push_back(w.normalized());
  }
}

}  // namespace

SimulatedCampaign simulate(const SensorModel& sensor, const SimulationConfig& config) {
  check_config(config);
  SimulatedCampaign out;
  out.sensor = sensor;
  out.config = config;
  Rng rng(config.seed);
  out.campaign = lattice_rows(sensor, config, rng, nullptr);
  // The validation set uses its own stream so that it does not depend on faults.
  Rng vrng(config.seed ^ 0x5A5A5A5A12345678ull);
  validation_rows(sensor, config, vrng, nullptr, out.validation, out.validation_true_direction);
  return out;
}

namespace {

/// The random stream of one plateau (kind 1) or validation temperature
/// (kind 2): the seed mixed with the kind and the temperature (splitmix64's
/// finaliser), so that each temperature's rows depend on it alone.
std::uint64_t thermal_stream_seed(std::uint64_t seed, std::uint64_t kind, int temperature_c) {
  std::uint64_t z = (kind << 32) ^ static_cast<std::uint64_t>(static_cast<std::uint32_t>(temperature_c + 1000));
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return seed ^ z ^ (z >> 31);
}

/// The list sorted, after checking its size, range and spacing.
std::vector<int> checked_temperatures(std::vector<int> list, const char* what) {
  const std::string name = std::string("simulate: ") + what;
  if (list.empty()) throw std::invalid_argument(name + ": no temperature");
  if (list.size() > kMaxThermalTemperatures) {
    throw std::invalid_argument(name + ": " + std::to_string(list.size()) + " temperatures, at most " +
                                std::to_string(kMaxThermalTemperatures));
  }
  std::sort(list.begin(), list.end());
  for (std::size_t k = 0; k < list.size(); ++k) {
    if (list[k] < kMinThermalTemperatureC || list[k] > kMaxThermalTemperatureC) {
      throw std::invalid_argument(name + ": " + std::to_string(list[k]) + " °C is outside [" +
                                  std::to_string(kMinThermalTemperatureC) + ", " +
                                  std::to_string(kMaxThermalTemperatureC) + "] °C");
    }
    if (k > 0 && list[k] - list[k - 1] < kMinPlateauSeparationC) {
      throw std::invalid_argument(name + ": " + std::to_string(list[k - 1]) + " and " + std::to_string(list[k]) +
                                  " °C are less than " + std::to_string(kMinPlateauSeparationC) +
                                  " °C apart (they would be one plateau)");
    }
  }
  return list;
}

}  // namespace

ThermalSimulation simulate_thermal(const SensorModel& sensor, const SimulationConfig& config) {
  check_config(config);
  if (!sensor.thermal.enabled) throw std::invalid_argument("simulate: the sensor has no thermal law");
  const double jitter = config.temperature_jitter_c;
  if (!(jitter >= 0.0 && jitter <= kMaxTemperatureJitterC)) {
    throw std::invalid_argument("simulate: the temperature jitter must be in [0, 1] °C");
  }
  ThermalSimulation out;
  out.sensor = sensor;
  out.config = config;
  out.plateau_c = checked_temperatures(config.plateau_c, "plateau temperatures");
  out.validation_c = checked_temperatures(config.validation_c, "validation temperatures");
  for (int t : out.plateau_c) {
    Rng rng(thermal_stream_seed(config.seed, 1, t));
    const RowTemperature rt{static_cast<double>(t), jitter};
    out.plateaus.push_back(lattice_rows(sensor, config, rng, &rt));
  }
  for (int t : out.validation_c) {
    Rng vrng(thermal_stream_seed(config.seed, 2, t));
    const RowTemperature rt{static_cast<double>(t), jitter};
    validation_rows(sensor, config, vrng, &rt, out.validation, out.validation_true_direction);
    out.validation_nominal_c.resize(out.validation.size(), t);
  }
  return out;
}

std::string thermal_campaign_file_name(int temperature_c) {
  char buf[48];
  std::snprintf(buf, sizeof buf, "campaign_%c%02dc.csv", temperature_c < 0 ? 'm' : 'p',
                temperature_c < 0 ? -temperature_c : temperature_c);
  return buf;
}

namespace {

/// The truth of the sensor and the campaign settings (every key of
/// truth_json but the validation rows).
nlohmann::json sensor_truth(const SensorModel& s, const SimulationConfig& c) {
  const DistortionParams& d = s.distortion;
  nlohmann::json j;
  j["preset"] = c.preset;
  j["seed"] = c.seed;
  j["detector"] = {{"width_px", s.width_px}, {"height_px", s.height_px}, {"pitch_mm", s.pitch_mm}};
  j["intrinsics"] = {{"f_px", s.intrinsics.f_px},
                     {"x0_px", s.intrinsics.x0_px},
                     {"y0_px", s.intrinsics.y0_px},
                     {"f_mm", s.intrinsics.f_px * s.pitch_mm},
                     {"x0_mm_from_centre", (s.intrinsics.x0_px - (s.width_px - 1) / 2.0) * s.pitch_mm},
                     {"y0_mm_from_centre", (s.intrinsics.y0_px - (s.height_px - 1) / 2.0) * s.pitch_mm}};
  j["alignment_rad"] = {{"phi1", s.alignment.phi1}, {"phi2", s.alignment.phi2}, {"phi3", s.alignment.phi3}};
  nlohmann::json bumps = nlohmann::json::array();
  for (const auto& b : d.bumps) {
    bumps.push_back({{"u", b.u}, {"v", b.v}, {"width", b.width}, {"ax_px", b.ax_px}, {"ay_px", b.ay_px}});
  }
  j["distortion"] = {{"model", "see ground/sim/include/starcal/ground/sim/simulator.hpp DistortionParams"},
                     {"k1", d.k1}, {"k2", d.k2}, {"p1", d.p1}, {"p2", d.p2}, {"s1", d.s1}, {"s2", d.s2},
                     {"bumps", bumps}, {"scurve_x_px", d.scurve_x_px}, {"scurve_y_px", d.scurve_y_px},
                     {"noise_px", d.noise_px}};
  // Field-dependent noise (preset field_noise): noise_px on axis, this in the corners.
  if (d.noise_corner_px > 0.0) j["distortion"]["noise_corner_px"] = d.noise_corner_px;
  if (s.psf.enabled) {
    j["psf"] = {{"model", "windowed centre of gravity of a pixel-integrated Gaussian at the true image point; "
                          "sigma = sigma_axis + (sigma_corner - sigma_axis) * r^2 / (half detector diagonal)^2, "
                          "r from the principal point"},
                {"sigma_axis_px", s.psf.sigma_axis_px}, {"sigma_corner_px", s.psf.sigma_corner_px},
                {"window_px", s.psf.window_px}};
  }
  nlohmann::json faults = {{"outlier_px", c.outlier_px}};
  faults["outlier_frames"] = nlohmann::json::array();
  for (const auto& [node, frame] : c.outlier_frames) {
    faults["outlier_frames"].push_back({{"azimuth_index", node / c.lattice}, {"elevation_index", node % c.lattice}, {"frame", frame}});
  }
  faults["missing_nodes"] = nlohmann::json::array();
  for (int node : c.missing_nodes) {
    faults["missing_nodes"].push_back({{"azimuth_index", node / c.lattice}, {"elevation_index", node % c.lattice}});
  }
  j["campaign"] = {{"lattice", c.lattice}, {"half_field_deg", c.half_field_deg}, {"frames", c.frames},
                   {"validation_points", c.validation_points}, {"faults", faults}};
  return j;
}

nlohmann::json thermal_law_json(const ThermalLaw& law) {
  return {{"reference_c", law.reference_c},
          {"f_ppm_per_c", law.f_ppm_per_c},
          {"x0_px_per_c", law.x0_px_per_c},
          {"y0_px_per_c", law.y0_px_per_c},
          {"k1_fraction_per_c", law.k1_fraction_per_c},
          {"model", "dT = T - reference_c; f(T) = f (1 + 1e-6 f_ppm_per_c dT); x0(T) = x0 + x0_px_per_c dT; "
                    "y0(T) = y0 + y0_px_per_c dT; k1(T) = k1 (1 + k1_fraction_per_c dT), with f, x0, y0, k1 the "
                    "values at reference_c (intrinsics, distortion); every other parameter is the same at every "
                    "temperature"}};
}

/// The optics at one temperature, as the truth lists them.
nlohmann::json optics_at(const SensorModel& sensor, int temperature_c) {
  const SensorModel at = sensor_at_temperature(sensor, temperature_c);
  return {{"temperature_c", temperature_c}, {"f_px", at.intrinsics.f_px}, {"x0_px", at.intrinsics.x0_px},
          {"y0_px", at.intrinsics.y0_px}, {"k1", at.distortion.k1}};
}

}  // namespace

nlohmann::json truth_json(const SimulatedCampaign& sim) {
  nlohmann::json j = sensor_truth(sim.sensor, sim.config);
  if (sim.sensor.thermal.enabled) {
    j["thermal"] = {{"law", thermal_law_json(sim.sensor.thermal)},
                    {"note", "every row at the reference temperature"}};
  }
  nlohmann::json rows = nlohmann::json::array();
  for (std::size_t k = 0; k < sim.validation.size(); ++k) {
    const auto& w = sim.validation_true_direction[k];
    rows.push_back({{"row", k}, {"azimuth_deg", sim.validation[k].azimuth_deg},
                    {"elevation_deg", sim.validation[k].elevation_deg},
                    {"direction", {w.x(), w.y(), w.z()}}});
  }
  j["validation_true_direction"] = rows;
  return j;
}

nlohmann::json thermal_truth_json(const ThermalSimulation& sim) {
  nlohmann::json j = sensor_truth(sim.sensor, sim.config);
  nlohmann::json plateaus = nlohmann::json::array();
  for (std::size_t k = 0; k < sim.plateau_c.size(); ++k) {
    nlohmann::json p = optics_at(sim.sensor, sim.plateau_c[k]);
    p["file"] = thermal_campaign_file_name(sim.plateau_c[k]);
    p["rows"] = sim.plateaus[k].size();
    plateaus.push_back(p);
  }
  nlohmann::json validation = nlohmann::json::array();
  std::size_t first = 0;
  for (int t : sim.validation_c) {
    std::size_t n = 0;
    while (first + n < sim.validation_nominal_c.size() && sim.validation_nominal_c[first + n] == t) ++n;
    nlohmann::json v = optics_at(sim.sensor, t);
    v["file"] = "validation.csv";
    v["first_row"] = first;
    v["rows"] = n;
    validation.push_back(v);
    first += n;
  }
  j["thermal"] = {{"law", thermal_law_json(sim.sensor.thermal)},
                  {"jitter_c", sim.config.temperature_jitter_c},
                  {"row_temperature", "each row's temperature_c is its nominal temperature plus a uniform jitter in "
                                      "[-jitter_c, +jitter_c]; its centroid is that of the sensor at exactly "
                                      "that temperature (a validation point: one temperature for its frames)"},
                  {"alignment", "the same at every temperature (one mounting for the whole thermal cycle)"},
                  {"plateaus", plateaus},
                  {"validation", validation}};
  nlohmann::json rows = nlohmann::json::array();
  for (std::size_t k = 0; k < sim.validation.size(); ++k) {
    const auto& w = sim.validation_true_direction[k];
    rows.push_back({{"row", k}, {"azimuth_deg", sim.validation[k].azimuth_deg},
                    {"elevation_deg", sim.validation[k].elevation_deg},
                    {"temperature_c", sim.validation[k].temperature_c},
                    {"nominal_temperature_c", sim.validation_nominal_c[k]},
                    {"direction", {w.x(), w.y(), w.z()}}});
  }
  j["validation_true_direction"] = rows;
  return j;
}

SimulatedScan simulate_scan(const SensorModel& sensor, const SimulationConfig& config, ScanConfig scan) {
  if (scan.steps < 1 || scan.frames < 1) throw std::invalid_argument("simulate: scan steps and frames must be at least 1");
  if (scan.sites.empty()) {
    const double o = config.half_field_deg * 2.0 / 3.0;
    scan.sites = {{0.0, 0.0}, {-o, -o}, {o, -o}, {-o, o}, {o, o}};
  }
  SimulatedScan out;
  out.config = scan;
  // One step of step_px on the detector is step_px / f radians of azimuth
  // (x) or elevation (y) near the axis; off axis it is a little different,
  // which a scan is allowed to be.
  const double step_deg = scan.step_px / sensor.intrinsics.f_px / kDegToRad;
  Rng rng(config.seed ^ 0x3C3C3C3C87654321ull);
  const double noise = sensor.distortion.noise_px;
  for (const auto& [az0, el0] : scan.sites) {
    for (int i = 0; i < scan.steps; ++i) {
      for (int k = 0; k < scan.steps; ++k) {
        const double az = az0 + i * step_deg, el = el0 + k * step_deg;
        const Eigen::Vector2d p = project_turntable(sensor, az, el);
        if (!(p.x() >= -0.5 && p.x() < sensor.width_px - 0.5 && p.y() >= -0.5 && p.y() < sensor.height_px - 0.5)) {
          char buf[160];
          std::snprintf(buf, sizeof buf, "simulate: scan star at az %.4f el %.4f deg falls off the detector (%.1f, %.1f)",
                        az, el, p.x(), p.y());
          throw std::runtime_error(buf);
        }
        for (int f = 0; f < scan.frames; ++f) {
          out.rows.push_back({az, el, p.x() + noise * rng.normal(), p.y() + noise * rng.normal()});
        }
      }
    }
  }
  return out;
}

nlohmann::json scan_truth_json(const SensorModel& sensor, const SimulatedScan& scan, int samples) {
  nlohmann::json sites = nlohmann::json::array();
  for (const auto& [az, el] : scan.config.sites) {
    const Eigen::Vector3d w = alignment_matrix(sensor.alignment) * turntable_direction(az * kDegToRad, el * kDegToRad);
    const Eigen::Vector2d ideal = pinhole_project(sensor.intrinsics, w);
    const Eigen::Vector2d t = ideal + lens_distortion(sensor, ideal);
    nlohmann::json phase = nlohmann::json::array(), mx = phase, cx = phase, my = phase, cy = phase;
    for (int k = 0; k < samples; ++k) {
      const double p = static_cast<double>(k) / samples;
      // The site's pixel, the phase p on one axis at a time (the bias is separable).
      const Eigen::Vector2d q(std::floor(t.x()) + p, std::floor(t.y()) + p);
      const Eigen::Vector2d b = centroid_bias(sensor, q);
      phase.push_back(p);
      mx.push_back(p + b.x() - std::floor(p + b.x()));
      cx.push_back(-b.x());
      my.push_back(p + b.y() - std::floor(p + b.y()));
      cy.push_back(-b.y());
    }
    nlohmann::json site = {{"azimuth_deg", az}, {"elevation_deg", el}, {"true_x_px", t.x()}, {"true_y_px", t.y()},
                           {"true_phase", phase}, {"x_measured_phase", mx}, {"x_correction_px", cx},
                           {"y_measured_phase", my}, {"y_correction_px", cy}};
    if (sensor.psf.enabled) site["psf_sigma_px"] = psf_sigma_px(sensor, t);
    sites.push_back(site);
  }
  return {{"steps", scan.config.steps}, {"step_px", scan.config.step_px}, {"frames", scan.config.frames},
          {"correction", "true - measured centroid, px, the value a fitted S-curve should add at the measured phase"},
          {"sites", sites}};
}

}  // namespace starcal::ground
