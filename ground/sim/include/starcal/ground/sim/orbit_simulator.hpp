// The simulated tracker on orbit (preset "orbit"): the paper preset's
// sensor after launch, its optics changed by amounts WE CHOOSE (not
// measured ones: a focal-length change in ppm, a shift of the principal
// point, a change of the radial coefficient k1), observing the bright-star
// list (star_list.hpp) from a circular low Earth orbit.
//
// Each frame: a time (a fixed cadence from the start), the Earth's
// barycentric velocity at that time (ERFA's eraEpv00) plus the spacecraft's
// orbital velocity, an attitude (the boresight drawn uniformly in a cap
// about the apex of the Earth's motion, so that the frames are NOT spread
// evenly about it and ignoring aberration biases the focal length; Sun and
// Earth kept out of the field), and every listed star brighter than the
// magnitude limit whose centroid lands on the detector: its apparent
// direction (apparent_place.hpp: eraPmpx, eraAb), the post-launch sensor's
// centroid (simulator.hpp project(): pinhole, distortion, S-curve) and
// Gaussian centroid noise. A fraction of the rows is misidentified: the row
// names another star of the list (its place and magnitude), or its centroid
// is moved to a random place on the detector.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "starcal/ground/sim/apparent_place.hpp"
#include "starcal/ground/sim/simulator.hpp"
#include "starcal/ground/sim/star_list.hpp"

namespace starcal::ground {

/// How the optics changed between the turntable and orbit (our choice):
///   f' = f (1 + 1e-6 focal_ppm),  x0' = x0 + x0_px,  y0' = y0 + y0_px,  k1' = k1 + k1
/// (k1 the radial coefficient of DistortionParams); all else unchanged.
struct OpticsChange {
  double focal_ppm = 250.0;
  double x0_px = 0.3;
  double y0_px = -0.2;
  double k1 = 0.003;
};

/// The ranges `starcal simulate` accepts for the change.
inline constexpr double kMaxFocalChangePpm = 5000.0;
inline constexpr int kMaxOrbitFrames = 20000;

/// The sensor after the change.
SensorModel sensor_after_change(const SensorModel& before, const OpticsChange& change);

/// A circular orbit, elements in ICRS axes (the Earth's equator of the ICRS).
struct CircularOrbit {
  double altitude_km = 500.0;
  double inclination_deg = 97.4;
  double raan_deg = 40.0;               ///< right ascension of the ascending node
  double argument_of_latitude_deg = 0.0;  ///< at the first frame
};

struct OrbitConfig {
  std::uint64_t seed = 1;
  int fit_frames = 200;      ///< frames in observations.csv
  int holdout_frames = 100;  ///< frames in holdout.csv (interleaved in time with the fit frames)
  double magnitude_limit = 5.5;
  double noise_px = 0.05;    ///< centroid noise, 1 sigma per axis
  double misidentified_fraction = 0.01;
  double edge_margin_px = 3.0;  ///< a star is measured when its centroid is this far inside the detector
  int min_stars = 5;            ///< an attitude with fewer stars in the field is drawn again
  OpticsChange change;
  CircularOrbit orbit;
  /// First frame at 0 h UTC of this date plus start_seconds; then one frame every cadence_s.
  int start_year = 2026, start_month = 3, start_day = 20;
  double start_seconds = 43200.0;
  double cadence_s = 300.0;
  double apex_cap_deg = 60.0;         ///< boresight within this angle of the Earth's apex
  double sun_exclusion_deg = 30.0;    ///< boresight at least this far from the Sun
  double earth_margin_deg = 5.0;      ///< field at least this far above the Earth's limb
  double temperature_c = 20.0;        ///< the sensor's temperature (the paper sensor's optics do not follow it)
};

/// One exposure.
struct OrbitFrame {
  int frame = 0;         ///< number, unique over both files, in time order
  bool holdout = false;  ///< in holdout.csv (else observations.csv)
  FrameTime time;
  double epoch_jyear = 0.0;
  Eigen::Matrix3d attitude = Eigen::Matrix3d::Identity();  ///< ICRS -> sensor frame, b = C r
  Eigen::Vector3d earth_velocity_km_s = Eigen::Vector3d::Zero();       ///< BCRS
  Eigen::Vector3d spacecraft_position_km = Eigen::Vector3d::Zero();    ///< geocentric, ICRS axes
  Eigen::Vector3d spacecraft_velocity_km_s = Eigen::Vector3d::Zero();  ///< geocentric, ICRS axes
  Eigen::Vector3d observer_velocity_km_s = Eigen::Vector3d::Zero();    ///< Earth + spacecraft
  double sun_distance_au = 1.0;
  int stars = 0;
  /// -1e6 (v · boresight) / c: the frame's change of image scale, ppm, that
  /// aberration makes (a fit that ignores it sees f scaled by this).
  double aberration_scale_ppm = 0.0;
};

/// How a row was misidentified.
enum class Misidentification { kNone = 0, kOtherStar = 1, kMovedCentroid = 2 };

/// One row: a star measured in a frame.
struct OrbitObservation {
  int frame_index = 0;   ///< into OrbitSimulation::frames
  ListedStar listed;     ///< the star the row names (another one when kOtherStar)
  int true_hip = 0;      ///< the star whose light made the centroid
  double x_px = 0.0, y_px = 0.0;  ///< measured centroid
  Eigen::Vector2d true_centroid_px = Eigen::Vector2d::Zero();  ///< without noise (of true_hip)
  Eigen::Vector3d apparent_direction = Eigen::Vector3d::Zero();  ///< of true_hip, ICRS axes
  Misidentification misidentified = Misidentification::kNone;
};

struct OrbitSimulation {
  OrbitConfig config;
  SensorModel before;  ///< the pre-launch (turntable) sensor
  SensorModel after;   ///< on orbit
  double list_epoch_jyear = 2000.0;
  bool list_has_proper_motion = false;
  std::size_t list_stars = 0;
  std::vector<OrbitFrame> frames;
  std::vector<OrbitObservation> fit;      ///< rows of observations.csv
  std::vector<OrbitObservation> holdout;  ///< rows of holdout.csv
};

/// Runs the simulation of `before` (the pre-launch sensor) on orbit,
/// deterministic given config.seed. Throws std::invalid_argument for a
/// setting out of range and std::runtime_error when no acceptable attitude
/// is found for a frame.
OrbitSimulation simulate_orbit(const SensorModel& before, const OrbitConfig& config, const StarList& list);

/// The observation CSV of `rows` (docs/conventions.md): with or without the
/// observer-velocity columns; the proper-motion columns when the list has them.
std::string observations_to_csv(const OrbitSimulation& sim, const std::vector<OrbitObservation>& rows,
                                bool with_velocity, std::string_view comment);

/// The "orbit" object of truth.json (docs/conventions.md).
nlohmann::json orbit_truth_json(const OrbitSimulation& sim);

}  // namespace starcal::ground
