// The tracker on orbit (see orbit_simulator.hpp).
#include "starcal/ground/sim/orbit_simulator.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include <Eigen/Geometry>

#include "rng.hpp"
#include "starcal/ground/core/geometry.hpp"

namespace starcal::ground {

using sim_detail::Rng;

namespace {

constexpr double kEarthRadiusKm = 6378.137;         // WGS 84 equatorial radius
constexpr double kEarthGmKm3S2 = 398600.4418;       // GM of the Earth, km^3/s^2
constexpr int kMaxAttitudeDraws = 100000;

void check_orbit_config(const OrbitConfig& c) {
  auto need = [](bool ok, const std::string& what) {
    if (!ok) throw std::invalid_argument("simulate: " + what);
  };
  need(c.fit_frames >= 1 && c.fit_frames <= kMaxOrbitFrames,
       "the fit frames must be in [1, " + std::to_string(kMaxOrbitFrames) + "]");
  need(c.holdout_frames >= 0 && c.holdout_frames <= kMaxOrbitFrames,
       "the holdout frames must be in [0, " + std::to_string(kMaxOrbitFrames) + "]");
  need(std::abs(c.change.focal_ppm) <= kMaxFocalChangePpm,
       "the focal-length change must be within +-" + std::to_string(static_cast<int>(kMaxFocalChangePpm)) + " ppm");
  need(std::abs(c.change.x0_px) <= 20.0 && std::abs(c.change.y0_px) <= 20.0,
       "the principal-point shift must be within +-20 px");
  need(std::abs(c.change.k1) <= 0.1, "the change of k1 must be within +-0.1");
  need(c.magnitude_limit >= -1.5 && c.magnitude_limit <= 20.0, "the magnitude limit must be in [-1.5, 20]");
  need(c.noise_px >= 0.0 && c.noise_px <= 5.0, "the centroid noise must be in [0, 5] px");
  need(c.misidentified_fraction >= 0.0 && c.misidentified_fraction <= 0.5,
       "the misidentified fraction must be in [0, 0.5]");
  need(c.edge_margin_px >= 0.0 && c.edge_margin_px < 100.0, "the edge margin must be in [0, 100) px");
  need(c.cadence_s > 0.0 && c.cadence_s <= 86400.0, "the cadence must be in (0, 86400] s");
  need(c.apex_cap_deg > 0.0 && c.apex_cap_deg <= 180.0, "the apex cap must be in (0, 180] deg");
  need(c.orbit.altitude_km >= 150.0 && c.orbit.altitude_km <= 40000.0, "the altitude must be in [150, 40000] km");
  need(c.min_stars >= 0, "the minimum star count must not be negative");
}

/// Position (km) and velocity (km/s) on the circular orbit, t seconds after the first frame.
void spacecraft_state(const CircularOrbit& o, double t, Eigen::Vector3d& r, Eigen::Vector3d& v) {
  const double radius = kEarthRadiusKm + o.altitude_km;
  const double n = std::sqrt(kEarthGmKm3S2 / (radius * radius * radius));
  const double u = o.argument_of_latitude_deg * kDegToRad + n * t;
  const double W = o.raan_deg * kDegToRad, i = o.inclination_deg * kDegToRad;
  const Eigen::Vector3d node(std::cos(W), std::sin(W), 0.0);
  const Eigen::Vector3d normal_in_plane(-std::sin(W) * std::cos(i), std::cos(W) * std::cos(i), std::sin(i));
  r = radius * (std::cos(u) * node + std::sin(u) * normal_in_plane);
  v = radius * n * (-std::sin(u) * node + std::cos(u) * normal_in_plane);
}

/// A unit vector uniformly distributed within `cap_rad` of the unit vector `axis`.
Eigen::Vector3d draw_in_cap(Rng& rng, const Eigen::Vector3d& axis, double cap_rad) {
  const double c = rng.uniform(std::cos(cap_rad), 1.0);
  const double s = std::sqrt(std::max(0.0, 1.0 - c * c));
  const double phi = rng.uniform(0.0, 2.0 * kPi);
  const Eigen::Vector3d e1 = axis.unitOrthogonal();
  const Eigen::Vector3d e2 = axis.cross(e1);
  return (c * axis + s * (std::cos(phi) * e1 + std::sin(phi) * e2)).normalized();
}

/// ICRS -> sensor rotation whose third row (the boresight) is b, rolled by `roll` about it.
Eigen::Matrix3d attitude_about(const Eigen::Vector3d& b, double roll) {
  const Eigen::Vector3d e1 = b.unitOrthogonal();
  const Eigen::Vector3d e2 = b.cross(e1);
  const Eigen::Vector3d x = std::cos(roll) * e1 + std::sin(roll) * e2;
  const Eigen::Vector3d y = b.cross(x);
  Eigen::Matrix3d c;
  c.row(0) = x.transpose();
  c.row(1) = y.transpose();
  c.row(2) = b.transpose();
  return c;
}

bool on_detector(const SensorModel& s, const Eigen::Vector2d& p, double margin) {
  return p.x() >= -0.5 + margin && p.x() < s.width_px - 0.5 - margin && p.y() >= -0.5 + margin &&
         p.y() < s.height_px - 0.5 - margin;
}

/// What one frame needs to decide which stars it sees.
struct FrameSky {
  const SensorModel* sensor = nullptr;
  const StarList* list = nullptr;
  std::vector<int> bright;          ///< list indices brighter than the limit
  std::vector<Eigen::Vector3d> dir;  ///< their catalogue directions
  double cos_reach = 0.0;           ///< candidates: within the field's corner radius (+1 deg) of the boresight
  double margin_px = 0.0;
};

/// The noise-free observations of the frame (no misidentification yet).
std::vector<OrbitObservation> frame_stars(const FrameSky& sky, const OrbitFrame& f, int frame_index,
                                          const Observer& observer) {
  std::vector<OrbitObservation> rows;
  const Eigen::Vector3d b = f.attitude.row(2).transpose();
  for (std::size_t k = 0; k < sky.bright.size(); ++k) {
    if (sky.dir[k].dot(b) < sky.cos_reach) continue;
    const ListedStar& star = sky.list->stars[static_cast<std::size_t>(sky.bright[k])];
    const Eigen::Vector3d d = apparent_direction(star, sky.list->epoch_jyear, f.epoch_jyear, observer);
    const Eigen::Vector3d w = f.attitude * d;
    if (w.z() <= 0.0) continue;
    const Eigen::Vector2d p = project(*sky.sensor, w);
    if (!on_detector(*sky.sensor, p, sky.margin_px)) continue;
    OrbitObservation o;
    o.frame_index = frame_index;
    o.listed = star;
    o.true_hip = star.hip;
    o.true_centroid_px = p;
    o.x_px = p.x();
    o.y_px = p.y();
    o.apparent_direction = d;
    rows.push_back(o);
  }
  return rows;
}

/// Noise on every row, then the misidentifications: another star of the
/// frame (or, alone in its frame, the list's next bright star) named, or the
/// centroid moved anywhere on the detector.
void measure(std::vector<OrbitObservation>& rows, const FrameSky& sky, const OrbitConfig& c, Rng& rng) {
  const std::size_t n = rows.size();
  std::vector<ListedStar> seen;
  for (const auto& o : rows) seen.push_back(o.listed);
  const auto& stars = sky.list->stars;
  for (std::size_t k = 0; k < n; ++k) {
    OrbitObservation& o = rows[k];
    o.x_px += c.noise_px * rng.normal();
    o.y_px += c.noise_px * rng.normal();
    if (!(rng.uniform() < c.misidentified_fraction)) continue;
    if (rng.uniform() < 0.5) {
      o.misidentified = Misidentification::kOtherStar;
      if (n > 1) {
        std::size_t j = static_cast<std::size_t>(rng.uniform() * static_cast<double>(n - 1));
        if (j >= k) ++j;  // any other star of the frame
        o.listed = seen[std::min(j, n - 1)];
      } else {
        std::size_t j = static_cast<std::size_t>(rng.uniform() * static_cast<double>(stars.size())) % stars.size();
        if (stars[j].hip == o.true_hip) j = (j + 1) % stars.size();
        o.listed = stars[j];
      }
    } else {
      o.misidentified = Misidentification::kMovedCentroid;
      const double m = c.edge_margin_px;
      o.x_px = rng.uniform(-0.5 + m, sky.sensor->width_px - 0.5 - m);
      o.y_px = rng.uniform(-0.5 + m, sky.sensor->height_px - 0.5 - m);
    }
  }
}

}  // namespace

SensorModel sensor_after_change(const SensorModel& before, const OpticsChange& change) {
  SensorModel after = before;
  after.intrinsics.f_px = before.intrinsics.f_px * (1.0 + 1e-6 * change.focal_ppm);
  after.intrinsics.x0_px = before.intrinsics.x0_px + change.x0_px;
  after.intrinsics.y0_px = before.intrinsics.y0_px + change.y0_px;
  after.distortion.k1 = before.distortion.k1 + change.k1;
  return after;
}

OrbitSimulation simulate_orbit(const SensorModel& before, const OrbitConfig& config, const StarList& list) {
  check_orbit_config(config);
  if (list.stars.empty()) throw std::invalid_argument("simulate: the star list is empty");
  OrbitSimulation sim;
  sim.config = config;
  sim.before = before;
  sim.after = sensor_after_change(before, config.change);
  sim.list_epoch_jyear = list.epoch_jyear;
  sim.list_has_proper_motion = list.has_proper_motion;
  sim.list_stars = list.stars.size();

  FrameSky sky;
  sky.sensor = &sim.after;
  sky.list = &list;
  sky.margin_px = config.edge_margin_px;
  for (std::size_t k = 0; k < list.stars.size(); ++k) {
    if (list.stars[k].mag > config.magnitude_limit) continue;
    sky.bright.push_back(static_cast<int>(k));
    sky.dir.push_back(catalogue_direction(list.stars[k]));
  }
  const double f = sim.after.intrinsics.f_px;
  const double half_diag = std::atan(std::hypot(0.5 * sim.after.width_px, 0.5 * sim.after.height_px) / f);
  sky.cos_reach = std::cos(half_diag + 1.0 * kDegToRad);
  const double limb_rad = std::asin(kEarthRadiusKm / (kEarthRadiusKm + config.orbit.altitude_km));
  const double min_earth_rad = limb_rad + half_diag + config.earth_margin_deg * kDegToRad;
  const double min_sun_cos = std::cos(config.sun_exclusion_deg * kDegToRad);

  Rng attitude_rng(config.seed ^ 0x0B17A77170DE5EEDull);
  Rng noise_rng(config.seed ^ 0x7E1E5C0BE5EEDull);
  const int total = config.fit_frames + config.holdout_frames;
  for (int k = 0; k < total; ++k) {
    OrbitFrame fr;
    fr.frame = k;
    // Holdout frames spread evenly through the run.
    fr.holdout = (static_cast<long>(k + 1) * config.holdout_frames) / total >
                 (static_cast<long>(k) * config.holdout_frames) / total;
    const double t = k * config.cadence_s;
    fr.time = utc_time(config.start_year, config.start_month, config.start_day, config.start_seconds + t);
    fr.epoch_jyear = julian_epoch(fr.time);
    const EarthState earth = earth_state(fr.time);
    spacecraft_state(config.orbit, t, fr.spacecraft_position_km, fr.spacecraft_velocity_km_s);
    fr.earth_velocity_km_s = earth.barycentric_velocity_km_s;
    fr.observer_velocity_km_s = fr.earth_velocity_km_s + fr.spacecraft_velocity_km_s;
    Observer obs;
    obs.barycentric_position_au = earth.barycentric_position_au + fr.spacecraft_position_km / kilometres_per_au();
    obs.barycentric_velocity_km_s = fr.observer_velocity_km_s;
    obs.sun_distance_au = (earth.heliocentric_position_au + fr.spacecraft_position_km / kilometres_per_au()).norm();
    fr.sun_distance_au = obs.sun_distance_au;
    const Eigen::Vector3d apex = fr.earth_velocity_km_s.normalized();
    const Eigen::Vector3d sun = -earth.heliocentric_position_au.normalized();
    const Eigen::Vector3d earth_dir = -fr.spacecraft_position_km.normalized();
    std::vector<OrbitObservation> rows;
    int draws = 0;
    for (;; ++draws) {
      if (draws == kMaxAttitudeDraws) {
        throw std::runtime_error("simulate: no attitude of frame " + std::to_string(k) +
                                 " keeps the Sun and the Earth out of the field with at least " +
                                 std::to_string(config.min_stars) + " stars in it");
      }
      const Eigen::Vector3d b = draw_in_cap(attitude_rng, apex, config.apex_cap_deg * kDegToRad);
      const double roll = attitude_rng.uniform(0.0, 2.0 * kPi);
      if (b.dot(sun) > min_sun_cos || std::acos(std::clamp(b.dot(earth_dir), -1.0, 1.0)) < min_earth_rad) continue;
      fr.attitude = attitude_about(b, roll);
      rows = frame_stars(sky, fr, k, obs);
      if (static_cast<int>(rows.size()) >= config.min_stars) break;
    }
    const Eigen::Vector3d b = fr.attitude.row(2).transpose();
    fr.aberration_scale_ppm = -1e6 * fr.observer_velocity_km_s.dot(b) / speed_of_light_km_s();
    fr.stars = static_cast<int>(rows.size());
    measure(rows, sky, config, noise_rng);
    auto& out = fr.holdout ? sim.holdout : sim.fit;
    out.insert(out.end(), rows.begin(), rows.end());
    sim.frames.push_back(fr);
  }
  return sim;
}

std::string observations_to_csv(const OrbitSimulation& sim, const std::vector<OrbitObservation>& rows,
                                bool with_velocity, std::string_view comment) {
  const bool pm = sim.list_has_proper_motion;
  std::string out;
  out.reserve(rows.size() * 160 + 256);
  out += "# ";
  out += comment;
  out += "\nframe,hip,x_px,y_px,ra_deg,dec_deg,";
  if (pm) out += "pmra_mas_yr,pmdec_mas_yr,";
  out += "time_utc,";
  if (with_velocity) out += "vx_km_s,vy_km_s,vz_km_s,";
  out += "temperature_c,mag\n";
  char buf[160];
  for (const auto& o : rows) {
    const OrbitFrame& f = sim.frames[static_cast<std::size_t>(o.frame_index)];
    std::snprintf(buf, sizeof buf, "%d,%d,%.6f,%.6f,%.8f,%.8f,", f.frame, o.listed.hip, o.x_px, o.y_px,
                  o.listed.ra_deg, o.listed.dec_deg);
    out += buf;
    if (pm) {
      std::snprintf(buf, sizeof buf, "%.4f,%.4f,", o.listed.pmra_mas_yr, o.listed.pmdec_mas_yr);
      out += buf;
    }
    out += iso8601_utc(f.time);
    out += ',';
    if (with_velocity) {
      const Eigen::Vector3d& v = f.observer_velocity_km_s;
      std::snprintf(buf, sizeof buf, "%.6f,%.6f,%.6f,", v.x(), v.y(), v.z());
      out += buf;
    }
    std::snprintf(buf, sizeof buf, "%.2f,%.2f\n", sim.config.temperature_c, o.listed.mag);
    out += buf;
  }
  return out;
}

namespace {

nlohmann::json vec_json(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

nlohmann::json optics_json(const SensorModel& s) {
  return {{"f_px", s.intrinsics.f_px}, {"x0_px", s.intrinsics.x0_px}, {"y0_px", s.intrinsics.y0_px},
          {"k1", s.distortion.k1}};
}

nlohmann::json misidentified_json(const OrbitSimulation& sim, const std::vector<OrbitObservation>& rows) {
  nlohmann::json list = nlohmann::json::array();
  for (std::size_t r = 0; r < rows.size(); ++r) {
    const auto& o = rows[r];
    if (o.misidentified == Misidentification::kNone) continue;
    list.push_back({{"row", r}, {"frame", sim.frames[static_cast<std::size_t>(o.frame_index)].frame},
                    {"kind", o.misidentified == Misidentification::kOtherStar ? "other_star" : "moved_centroid"},
                    {"true_hip", o.true_hip}, {"listed_hip", o.listed.hip}});
  }
  return list;
}

double mean_scale_ppm(const OrbitSimulation& sim, bool holdout) {
  double sum = 0.0;
  long n = 0;
  for (const auto& f : sim.frames) {
    if (f.holdout != holdout) continue;
    sum += f.aberration_scale_ppm * f.stars;
    n += f.stars;
  }
  return n > 0 ? sum / static_cast<double>(n) : 0.0;
}

}  // namespace

nlohmann::json orbit_truth_json(const OrbitSimulation& sim) {
  const OrbitConfig& c = sim.config;
  nlohmann::json frames = nlohmann::json::array();
  for (const auto& f : sim.frames) {
    nlohmann::json att = nlohmann::json::array();
    for (int i = 0; i < 3; ++i) att.push_back({f.attitude(i, 0), f.attitude(i, 1), f.attitude(i, 2)});
    const Eigen::Vector3d b = f.attitude.row(2).transpose();
    double ra = std::atan2(b.y(), b.x()) / kDegToRad;
    if (ra < 0.0) ra += 360.0;
    frames.push_back({{"frame", f.frame}, {"file", f.holdout ? "holdout.csv" : "observations.csv"},
                      {"time_utc", iso8601_utc(f.time)}, {"epoch_jyear", f.epoch_jyear},
                      {"attitude_icrs_to_sensor", att},
                      {"boresight_ra_deg", ra}, {"boresight_dec_deg", std::asin(std::clamp(b.z(), -1.0, 1.0)) / kDegToRad},
                      {"earth_velocity_km_s", vec_json(f.earth_velocity_km_s)},
                      {"spacecraft_position_km", vec_json(f.spacecraft_position_km)},
                      {"spacecraft_velocity_km_s", vec_json(f.spacecraft_velocity_km_s)},
                      {"observer_velocity_km_s", vec_json(f.observer_velocity_km_s)},
                      {"sun_distance_au", f.sun_distance_au}, {"stars", f.stars},
                      {"aberration_scale_ppm", f.aberration_scale_ppm}});
  }
  std::size_t misid_fit = 0, misid_holdout = 0;
  for (const auto& o : sim.fit) misid_fit += o.misidentified != Misidentification::kNone;
  for (const auto& o : sim.holdout) misid_holdout += o.misidentified != Misidentification::kNone;
  const double radius = kEarthRadiusKm + c.orbit.altitude_km;
  const double period = 2.0 * kPi * std::sqrt(radius * radius * radius / kEarthGmKm3S2);
  nlohmann::json j;
  j["note"] = "the change of optics is chosen by the simulator, not measured on any tracker";
  j["optics_before"] = optics_json(sim.before);
  j["optics_after"] = optics_json(sim.after);
  j["change"] = {{"focal_ppm", c.change.focal_ppm}, {"x0_px", c.change.x0_px}, {"y0_px", c.change.y0_px},
                 {"k1", c.change.k1},
                 {"model", "f' = f (1 + 1e-6 focal_ppm); x0' = x0 + x0_px; y0' = y0 + y0_px; k1' = k1 + k1, k1 the "
                           "radial coefficient of the distortion (displacement f (u, v) k1 r^2, u = (x_ideal - "
                           "x0) / f, v = (y_ideal - y0) / f, r^2 = u^2 + v^2); everything else as before"}};
  j["orbit"] = {{"kind", "circular"}, {"axes", "ICRS (geocentric)"}, {"altitude_km", c.orbit.altitude_km},
                {"radius_km", radius}, {"inclination_deg", c.orbit.inclination_deg}, {"raan_deg", c.orbit.raan_deg},
                {"argument_of_latitude_deg_at_first_frame", c.orbit.argument_of_latitude_deg},
                {"period_s", period}, {"speed_km_s", std::sqrt(kEarthGmKm3S2 / radius)}};
  j["star_list"] = {{"file", "ground/sim/data/bright_stars.csv"}, {"stars", sim.list_stars},
                    {"epoch_jyear", sim.list_epoch_jyear}, {"proper_motion", sim.list_has_proper_motion},
                    {"magnitude_limit", c.magnitude_limit}};
  j["apparent_place"] = "ERFA: eraPmpx (proper motion to the frame's epoch, no parallax), eraAb (observer velocity "
                        "= Earth's barycentric velocity from eraEpv00 + the spacecraft's orbital velocity)";
  j["cadence_s"] = c.cadence_s;
  j["noise_px"] = c.noise_px;
  j["edge_margin_px"] = c.edge_margin_px;
  j["temperature_c"] = c.temperature_c;
  j["pointing"] = {{"apex_cap_deg", c.apex_cap_deg}, {"sun_exclusion_deg", c.sun_exclusion_deg},
                   {"earth_margin_deg", c.earth_margin_deg}, {"min_stars", c.min_stars}};
  j["aberration"] = {{"mean_scale_ppm_observations", mean_scale_ppm(sim, false)},
                     {"mean_scale_ppm_holdout", mean_scale_ppm(sim, true)},
                     {"meaning", "star-weighted mean over the file's frames of -1e6 (v . boresight) / c: to first "
                                 "order a fit that ignores aberration finds f (1 + 1e-6 this)"}};
  j["misidentified"] = {{"fraction", c.misidentified_fraction},
                        {"observations_rows", sim.fit.size()}, {"observations_misidentified", misid_fit},
                        {"holdout_rows", sim.holdout.size()}, {"holdout_misidentified", misid_holdout},
                        {"observations.csv", misidentified_json(sim, sim.fit)},
                        {"holdout.csv", misidentified_json(sim, sim.holdout)}};
  j["frames"] = frames;
  return j;
}

}  // namespace starcal::ground
