// The bright-star list and the orbit preset: the list as committed and
// compiled in, the files' columns, and the simulator's self-consistency
// against apparent places computed here with ERFA directly.
#include <gtest/gtest.h>

#include <erfa.h>
#include <erfam.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <nlohmann/json.hpp>

#include "starcal/ground/core/geometry.hpp"
#include "starcal/ground/io/csv_records.hpp"
#include "starcal/ground/sim/orbit_simulator.hpp"
#include "starcal/ground/sim/simulator.hpp"
#include "starcal/ground/sim/star_list.hpp"
#include "support/cli_contract.hpp"

namespace {

namespace fs = std::filesystem;
namespace sg = starcal::ground;
using starcal::badinput::entries;
using starcal::badinput::joined;
using starcal::badinput::lines_of;
using starcal::badinput::quote;
using starcal::badinput::read_text;
using starcal::badinput::run_cli;
using starcal::badinput::TempDir;

const sg::ListedStar* find_star(int hip) {
  for (const auto& s : sg::bright_star_list().stars)
    if (s.hip == hip) return &s;
  return nullptr;
}

TEST(StarList, TheCompiledInListIsTheCommittedFile) {
  const std::string committed = read_text(fs::path(STARCAL_SOURCE_DIR) / "ground/sim/data/bright_stars.csv");
  EXPECT_EQ(std::string(sg::bright_star_list_csv()), committed);
}

TEST(StarList, KnownStarsSitAtTheirPlaces) {
  const auto& list = sg::bright_star_list();
  EXPECT_EQ(list.stars.size(), 5044u);
  EXPECT_EQ(list.epoch_jyear, 2000.0);
  EXPECT_FALSE(list.has_proper_motion);
  struct Known {
    int hip;
    double ra, dec, mag;
  };
  // ICRS places at J2000.0 (Sirius and Arcturus move > 1"/yr: these are not
  // their J1991.25 Hipparcos places).
  for (const Known& k : {Known{32349, 101.287, -16.716, -1.44}, Known{91262, 279.235, 38.784, 0.03},
                         Known{69673, 213.915, 19.182, -0.05}, Known{11767, 37.955, 89.264, 1.97}}) {
    const sg::ListedStar* s = find_star(k.hip);
    ASSERT_NE(s, nullptr) << k.hip;
    EXPECT_NEAR(s->ra_deg, k.ra, 1e-3) << k.hip;
    EXPECT_NEAR(s->dec_deg, k.dec, 1e-3) << k.hip;
    EXPECT_NEAR(s->mag, k.mag, 0.01) << k.hip;
  }
  for (const auto& s : list.stars) EXPECT_LE(s.mag, 6.0) << s.hip;
}

// The real sky, not a uniform one: the bright stars crowd the Milky Way.
TEST(StarList, StarsCrowdTheGalacticPlane) {
  const double ra = 192.85948 * sg::kDegToRad, dec = 27.12825 * sg::kDegToRad;  // north galactic pole, ICRS
  const Eigen::Vector3d pole(std::cos(dec) * std::cos(ra), std::cos(dec) * std::sin(ra), std::sin(dec));
  std::size_t low = 0;
  for (const auto& s : sg::bright_star_list().stars) low += std::abs(sg::catalogue_direction(s).dot(pole)) < std::sin(20.0 * sg::kDegToRad);
  const double fraction = static_cast<double>(low) / sg::bright_star_list().stars.size();
  std::printf("  fraction within 20 deg of the galactic plane: %.3f (uniform sky: 0.342)\n", fraction);
  EXPECT_GT(fraction, 0.42);
}

TEST(StarList, BadListsSayWhereAndWhy) {
  auto message = [](const std::string& text) {
    try {
      (void)sg::parse_star_list(text, "list.csv", 2000.0);
    } catch (const std::runtime_error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  const std::string head = "hip,ra_deg,dec_deg,mag\n";
  EXPECT_EQ(message(head + "1,10,20,3\n1,11,21,4\n"), "list.csv:3: Hipparcos number 1 repeats");
  EXPECT_EQ(message(head + "1,360,20,3\n"), "list.csv:2: column 'ra_deg': 360 is outside [0, 360)");
  EXPECT_EQ(message(head + "1,10,-90.5,3\n"), "list.csv:2: column 'dec_deg': -90.5 is outside [-90, 90]");
  EXPECT_EQ(message(head + "1.5,10,20,3\n"), "list.csv:2: column 'hip': 1.5 is not a positive whole number");
  EXPECT_EQ(message("hip,ra_deg,dec_deg,mag,pmra_mas_yr\n1,10,20,3,5\n"),
            "list.csv: pmra_mas_yr and pmdec_mas_yr go together: the list has one without the other");
  const auto with_pm = sg::parse_star_list("hip,ra_deg,dec_deg,mag,pmra_mas_yr,pmdec_mas_yr\n7,1,2,3,-546,-1223\n",
                                           "list.csv", 2000.0);
  ASSERT_EQ(with_pm.stars.size(), 1u);
  EXPECT_TRUE(with_pm.has_proper_motion);
  EXPECT_EQ(with_pm.stars[0].pmdec_mas_yr, -1223.0);
}

/// The apparent direction computed here, from the row's own numbers, with ERFA.
Eigen::Vector3d erfa_apparent(double ra_deg, double dec_deg, const std::string& time_utc, const Eigen::Vector3d& v_km_s,
                              double sun_distance_au, double pmra_mas_yr = 0.0, double pmdec_mas_yr = 0.0) {
  int y = 0, mo = 0, d = 0, h = 0, mi = 0;
  double sec = 0.0;
  EXPECT_EQ(std::sscanf(time_utc.c_str(), "%d-%d-%dT%d:%d:%lfZ", &y, &mo, &d, &h, &mi, &sec), 6) << time_utc;
  double u1, u2, a1, a2, t1, t2;
  EXPECT_EQ(eraDtf2d("UTC", y, mo, d, h, mi, sec, &u1, &u2), 0);
  EXPECT_EQ(eraUtctai(u1, u2, &a1, &a2), 0);
  EXPECT_EQ(eraTaitt(a1, a2, &t1, &t2), 0);
  double pob[3] = {0, 0, 0}, pco[3], ppr[3];
  const double mas = ERFA_DAS2R / 1000.0;
  eraPmpx(ra_deg * ERFA_DD2R, dec_deg * ERFA_DD2R, pmra_mas_yr * mas / std::cos(dec_deg * ERFA_DD2R),
          pmdec_mas_yr * mas, 0.0, 0.0, eraEpj(t1, t2) - 2000.0, pob, pco);
  double beta[3];
  for (int k = 0; k < 3; ++k) beta[k] = v_km_s[k] * 1000.0 / ERFA_CMPS;
  eraAb(pco, beta, sun_distance_au, std::sqrt(1.0 - eraPdp(beta, beta)), ppr);
  return Eigen::Vector3d(ppr[0], ppr[1], ppr[2]).normalized();
}

/// The sensor-frame direction of a measured centroid through the sensor's
/// true optics: the centroider's bias and the distortion undone by
/// fixed-point iteration, then the pinhole (the paper's eq. 10).
Eigen::Vector3d unproject(const sg::SensorModel& s, double x, double y) {
  const Eigen::Vector2d measured(x, y);
  Eigen::Vector2d t = measured;
  for (int k = 0; k < 200; ++k) t = measured - sg::centroid_bias(s, t);
  Eigen::Vector2d ideal = t;
  for (int k = 0; k < 200; ++k) ideal = t - sg::lens_distortion(s, ideal);
  return sg::star_vector(s.intrinsics, ideal.x(), ideal.y());
}

double angle_px(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double f_px) {
  return std::atan2(a.cross(b).norm(), a.dot(b)) * f_px;
}

// Without noise and misidentification every centroid, turned back through
// the true post-launch optics and the frame's attitude, is the ERFA place.
TEST(OrbitSimulator, NoiseFreeCentroidsTurnBackOntoTheErfaPlaces) {
  sg::OrbitConfig c;
  c.fit_frames = 6;
  c.holdout_frames = 2;
  c.noise_px = 0.0;
  c.misidentified_fraction = 0.0;
  const auto sim = sg::simulate_orbit(sg::preset_sensor("paper"), c, sg::bright_star_list());
  ASSERT_EQ(sim.frames.size(), 8u);
  double worst = 0.0, sum2_catalogue = 0.0;
  std::size_t rows = 0;
  for (const auto* set : {&sim.fit, &sim.holdout}) {
    for (const auto& o : *set) {
      const auto& f = sim.frames[static_cast<std::size_t>(o.frame_index)];
      const Eigen::Vector3d d = erfa_apparent(o.listed.ra_deg, o.listed.dec_deg, sg::iso8601_utc(f.time),
                                              f.observer_velocity_km_s, f.sun_distance_au);
      const Eigen::Vector3d seen = f.attitude.transpose() * unproject(sim.after, o.x_px, o.y_px);
      worst = std::max(worst, angle_px(seen, d, sim.after.intrinsics.f_px));
      sum2_catalogue += std::pow(angle_px(seen, sg::catalogue_direction(o.listed), sim.after.intrinsics.f_px), 2);
      ++rows;
    }
  }
  EXPECT_GT(rows, 8u * 5u);
  EXPECT_LT(worst, 1e-6);                // px
  // Aberration moves a star by up to 0.5 px (20" at 30 km/s, 1 px = 71"), least near the apex.
  EXPECT_GT(std::sqrt(sum2_catalogue / rows), 0.1);
  // The post-launch optics are the pre-launch ones changed as asked.
  EXPECT_NEAR(sim.after.intrinsics.f_px / sim.before.intrinsics.f_px - 1.0, 250e-6, 1e-12);
  EXPECT_NEAR(sim.after.intrinsics.x0_px - sim.before.intrinsics.x0_px, 0.3, 1e-12);
  EXPECT_NEAR(sim.after.intrinsics.y0_px - sim.before.intrinsics.y0_px, -0.2, 1e-12);
}

// A list with proper motions: the rows carry them, and the stars are seen
// where they have moved to (26 years at up to 2"/yr: up to 0.7 px).
TEST(OrbitSimulator, ProperMotionsMoveTheStars) {
  sg::StarList list = sg::bright_star_list();
  list.has_proper_motion = true;
  for (std::size_t k = 0; k < list.stars.size(); ++k) {
    list.stars[k].pmra_mas_yr = 2000.0 * std::sin(0.7 * static_cast<double>(k));
    list.stars[k].pmdec_mas_yr = 2000.0 * std::cos(1.3 * static_cast<double>(k));
  }
  sg::OrbitConfig c;
  c.fit_frames = 4;
  c.holdout_frames = 0;
  c.noise_px = 0.0;
  c.misidentified_fraction = 0.0;
  const auto sim = sg::simulate_orbit(sg::preset_sensor("paper"), c, list);
  double worst = 0.0, moved = 0.0;
  for (const auto& o : sim.fit) {
    const auto& f = sim.frames[static_cast<std::size_t>(o.frame_index)];
    const std::string t = sg::iso8601_utc(f.time);
    const Eigen::Vector3d seen = f.attitude.transpose() * unproject(sim.after, o.x_px, o.y_px);
    const double px = sim.after.intrinsics.f_px;
    worst = std::max(worst, angle_px(seen, erfa_apparent(o.listed.ra_deg, o.listed.dec_deg, t, f.observer_velocity_km_s,
                                                         f.sun_distance_au, o.listed.pmra_mas_yr, o.listed.pmdec_mas_yr),
                                     px));
    moved = std::max(moved, angle_px(seen, erfa_apparent(o.listed.ra_deg, o.listed.dec_deg, t, f.observer_velocity_km_s,
                                                         f.sun_distance_au), px));
  }
  EXPECT_LT(worst, 1e-6);
  EXPECT_GT(moved, 0.3);
  const std::string csv = sg::observations_to_csv(sim, sim.fit, true, "c");
  EXPECT_EQ(lines_of(csv)[1], "frame,hip,x_px,y_px,ra_deg,dec_deg,pmra_mas_yr,pmdec_mas_yr,time_utc,vx_km_s,vy_km_s,"
                              "vz_km_s,temperature_c,mag");
}

struct OrbitFiles {
  TempDir tmp{"orbit-sim"};
  fs::path out;
  nlohmann::json truth;
  OrbitFiles() {
    out = tmp / "run";
    const auto r = run_cli("simulate --preset orbit --frames 2 --validation-points 20 --out " + quote(out), tmp.path());
    EXPECT_EQ(r.status, 0) << r.all();
    truth = nlohmann::json::parse(read_text(out / "truth.json"));
  }
};

const OrbitFiles& orbit_files() {
  static const OrbitFiles files;
  return files;
}

const char* const kHeader = "frame,hip,x_px,y_px,ra_deg,dec_deg,time_utc,vx_km_s,vy_km_s,vz_km_s,temperature_c,mag";

TEST(OrbitSimulator, FilesHaveTheContractColumns) {
  const auto& f = orbit_files();
  std::vector<std::string> names = entries(f.out);
  std::sort(names.begin(), names.end());
  EXPECT_EQ(joined(names),
            "campaign.csv, holdout.csv, observations.csv, observations_no_velocity.csv, truth.json, validation.csv");
  EXPECT_EQ(lines_of(read_text(f.out / "observations.csv"))[1], kHeader);
  EXPECT_EQ(lines_of(read_text(f.out / "holdout.csv"))[1], kHeader);
  EXPECT_EQ(lines_of(read_text(f.out / "observations_no_velocity.csv"))[1],
            "frame,hip,x_px,y_px,ra_deg,dec_deg,time_utc,temperature_c,mag");
  // The same rows without the velocity.
  const auto with = sg::read_csv_records(f.out / "observations.csv");
  const auto without = sg::read_csv_records(f.out / "observations_no_velocity.csv");
  ASSERT_EQ(with.rows.size(), without.rows.size());
  for (std::size_t r = 0; r < with.rows.size(); ++r) {
    ASSERT_EQ(with.rows[r][2], without.rows[r][2]);
    ASSERT_EQ(with.rows[r][6], without.rows[r][6]);
  }
  // Fit and holdout frames are different frames, 200 and 100 of them.
  std::set<std::string> fit_frames, holdout_frames;
  for (const auto& row : with.rows) fit_frames.insert(row[0]);
  for (const auto& row : sg::read_csv_records(f.out / "holdout.csv").rows) holdout_frames.insert(row[0]);
  EXPECT_EQ(fit_frames.size(), 200u);
  EXPECT_EQ(holdout_frames.size(), 100u);
  for (const auto& fr : holdout_frames) EXPECT_EQ(fit_frames.count(fr), 0u) << fr;
  for (const char* key : {"optics_before", "optics_after", "change", "orbit", "frames", "misidentified", "aberration"})
    EXPECT_TRUE(f.truth["orbit"].contains(key)) << key;
  EXPECT_EQ(f.truth["orbit"]["frames"].size(), 300u);
}

// The ground data are the paper preset's campaign: the same rows.
TEST(OrbitSimulator, TheGroundCampaignIsThePaperSensors) {
  const auto& f = orbit_files();
  TempDir tmp("orbit-paper");
  const auto r = run_cli("simulate --preset paper --frames 2 --validation-points 20 --out " + quote(tmp / "p"), tmp.path());
  ASSERT_EQ(r.status, 0) << r.all();
  for (const char* file : {"campaign.csv", "validation.csv"}) {
    auto a = lines_of(read_text(f.out / file)), b = lines_of(read_text(tmp / "p" / file));
    ASSERT_EQ(a.size(), b.size()) << file;
    a.erase(a.begin());  // the comment names the preset
    b.erase(b.begin());
    EXPECT_EQ(a, b) << file;
  }
  EXPECT_EQ(f.truth["intrinsics"], nlohmann::json::parse(read_text(tmp / "p" / "truth.json"))["intrinsics"]);
  EXPECT_EQ(f.truth["orbit"]["optics_before"]["f_px"], f.truth["intrinsics"]["f_px"]);
}

// From the files alone: every correctly identified centroid, turned back
// through the true post-launch optics and its frame's attitude, lies on the
// place computed here with ERFA within the centroid noise; the catalogue
// place (aberration ignored) does not.
TEST(OrbitSimulator, RowsTurnBackOntoTheErfaPlacesWithinTheNoise) {
  const auto& f = orbit_files();
  const auto& o = f.truth["orbit"];
  sg::SensorModel after = sg::preset_sensor("paper");
  after.intrinsics.f_px = o["optics_after"]["f_px"];
  after.intrinsics.x0_px = o["optics_after"]["x0_px"];
  after.intrinsics.y0_px = o["optics_after"]["y0_px"];
  after.distortion.k1 = o["optics_after"]["k1"];
  std::map<int, const nlohmann::json*> frames;
  for (const auto& fr : o["frames"]) frames[fr["frame"].get<int>()] = &fr;
  std::set<std::size_t> misidentified;
  for (const auto& m : o["misidentified"]["observations.csv"]) misidentified.insert(m["row"].get<std::size_t>());
  const auto rec = sg::read_csv_records(f.out / "observations.csv");
  double sum2 = 0.0, sum2_catalogue = 0.0, worst = 0.0, speed_lo = 1e9, speed_hi = 0.0;
  std::size_t n = 0, misidentified_far = 0;
  for (std::size_t r = 0; r < rec.rows.size(); ++r) {
    const auto& row = rec.rows[r];
    const nlohmann::json& fr = *frames.at(std::stoi(row[0]));
    Eigen::Matrix3d C;
    for (int i = 0; i < 3; ++i)
      for (int k = 0; k < 3; ++k) C(i, k) = fr["attitude_icrs_to_sensor"][i][k];
    const Eigen::Vector3d v(std::stod(row[7]), std::stod(row[8]), std::stod(row[9]));
    speed_lo = std::min(speed_lo, v.norm());
    speed_hi = std::max(speed_hi, v.norm());
    ASSERT_EQ(row[6], fr["time_utc"].get<std::string>());
    const double ra = std::stod(row[4]), dec = std::stod(row[5]);
    const Eigen::Vector3d d = erfa_apparent(ra, dec, row[6], v, fr["sun_distance_au"]);
    const Eigen::Vector3d seen = C.transpose() * unproject(after, std::stod(row[2]), std::stod(row[3]));
    const double e = angle_px(seen, d, after.intrinsics.f_px);
    if (misidentified.count(r)) {
      misidentified_far += e > 2.0;
      continue;
    }
    const sg::ListedStar star{0, ra, dec, 0.0};
    const double ec = angle_px(seen, sg::catalogue_direction(star), after.intrinsics.f_px);
    sum2 += e * e;
    sum2_catalogue += ec * ec;
    worst = std::max(worst, e);
    ++n;
  }
  const double rms = std::sqrt(sum2 / n), rms_catalogue = std::sqrt(sum2_catalogue / n);
  std::printf("  %zu rows: rms %.4f px from the ERFA place (noise 0.05 px per axis: 0.0707), %.4f px from the "
              "catalogue place; speeds %.2f to %.2f km/s\n", n, rms, rms_catalogue, speed_lo, speed_hi);
  // The noise is added after the centroider's S-curve, whose slope (up to
  // 2 pi 0.042 = 0.26) turning back amplifies it by about 4 %.
  EXPECT_NEAR(rms, 0.05 * std::sqrt(2.0) * 1.04, 0.005);
  EXPECT_LT(worst, 0.35);
  EXPECT_GT(rms_catalogue, 0.15);
  EXPECT_GT(speed_lo, 30.0 - 8.5);
  EXPECT_LT(speed_hi, 30.0 + 8.5);
  EXPECT_GE(misidentified_far, misidentified.size() * 9 / 10);
}

// The observer velocity: the Earth's barycentric velocity computed here with
// eraEpv00 at the frame's time, plus a circular orbital velocity.
TEST(OrbitSimulator, VelocitiesAreTheEarthsPlusTheOrbit) {
  const auto& o = orbit_files().truth["orbit"];
  const double speed = o["orbit"]["speed_km_s"];
  EXPECT_NEAR(speed, 7.6126, 1e-3);
  for (const auto& fr : o["frames"]) {
    const std::string t = fr["time_utc"];
    int y = 0, mo = 0, d = 0, h = 0, mi = 0;
    double sec = 0.0, u1, u2, a1, a2, t1, t2, pvh[2][3], pvb[2][3];
    ASSERT_EQ(std::sscanf(t.c_str(), "%d-%d-%dT%d:%d:%lfZ", &y, &mo, &d, &h, &mi, &sec), 6);
    ASSERT_EQ(eraDtf2d("UTC", y, mo, d, h, mi, sec, &u1, &u2), 0);
    ASSERT_EQ(eraUtctai(u1, u2, &a1, &a2), 0);
    ASSERT_EQ(eraTaitt(a1, a2, &t1, &t2), 0);
    ASSERT_EQ(eraEpv00(t1, t2, pvh, pvb), 0);
    Eigen::Vector3d earth, sc_r, sc_v, obs;
    for (int k = 0; k < 3; ++k) {
      earth[k] = pvb[1][k] * ERFA_DAU / 1000.0 / 86400.0;
      sc_r[k] = fr["spacecraft_position_km"][k];
      sc_v[k] = fr["spacecraft_velocity_km_s"][k];
      obs[k] = fr["observer_velocity_km_s"][k];
      EXPECT_NEAR(fr["earth_velocity_km_s"][k].get<double>(), earth[k], 1e-6);
    }
    EXPECT_NEAR(sc_v.norm(), speed, 1e-9);
    EXPECT_NEAR(sc_r.norm(), o["orbit"]["radius_km"].get<double>(), 1e-6);
    EXPECT_NEAR(sc_r.dot(sc_v), 0.0, 1e-6);
    EXPECT_NEAR((obs - earth - sc_v).norm(), 0.0, 1e-6);
  }
}

TEST(OrbitSimulator, AboutOnePercentOfTheRowsAreMisidentified) {
  const auto& m = orbit_files().truth["orbit"]["misidentified"];
  const double rows = m["observations_rows"].get<double>() + m["holdout_rows"].get<double>();
  const double bad = m["observations_misidentified"].get<double>() + m["holdout_misidentified"].get<double>();
  std::printf("  %.0f of %.0f rows misidentified (%.2f %%)\n", bad, rows, 100.0 * bad / rows);
  EXPECT_GT(rows, 5000.0);
  EXPECT_NEAR(bad / rows, 0.01, 0.004);
  std::size_t other = 0, moved = 0;
  for (const auto& e : m["observations.csv"]) {
    const std::string kind = e["kind"];
    other += kind == "other_star";
    moved += kind == "moved_centroid";
    if (kind == "other_star") EXPECT_NE(e["true_hip"], e["listed_hip"]);
    if (kind == "moved_centroid") EXPECT_EQ(e["true_hip"], e["listed_hip"]);
  }
  EXPECT_GT(other, 0u);
  EXPECT_GT(moved, 0u);
}

// The frames lean towards the apex: ignoring aberration would shrink the
// fitted focal length by tens of ppm.
TEST(OrbitSimulator, FramesLeanTowardsTheApex) {
  const auto& a = orbit_files().truth["orbit"]["aberration"];
  std::printf("  aberration scale: %.1f ppm (fit frames), %.1f ppm (holdout)\n",
              a["mean_scale_ppm_observations"].get<double>(), a["mean_scale_ppm_holdout"].get<double>());
  EXPECT_LT(a["mean_scale_ppm_observations"].get<double>(), -40.0);
  EXPECT_LT(a["mean_scale_ppm_holdout"].get<double>(), -40.0);
}

/// Every key path of `j` under `prefix` that holds a value or an array (arrays of objects as "[]").
void key_paths(const nlohmann::json& j, const std::string& prefix, std::set<std::string>& out) {
  if (j.is_object()) {
    for (const auto& [k, v] : j.items()) {
      const bool rows = v.is_array() && !v.empty() && v.front().is_object();
      if (!v.is_object()) out.insert(prefix + "." + k + (rows ? "[]" : ""));
      key_paths(v, prefix + "." + k, out);
    }
  } else if (j.is_array() && !j.empty() && j.front().is_object()) {
    for (const auto& e : j) key_paths(e, prefix + "[]", out);
  }
}

TEST(OrbitSimulator, EveryTruthKeyIsDocumented) {
  const std::string doc = read_text(fs::path(STARCAL_SOURCE_DIR) / "docs" / "conventions.md");
  std::set<std::string> paths;
  key_paths(orbit_files().truth["orbit"], "orbit", paths);
  EXPECT_GT(paths.size(), 50u);
  for (const auto& p : paths) EXPECT_NE(doc.find("`" + p + "`"), std::string::npos) << "docs/conventions.md lacks `" << p << "`";
  for (const char* column : {"frame", "hip", "x_px", "ra_deg", "dec_deg", "pmra_mas_yr", "pmdec_mas_yr", "time_utc",
                             "epoch_jyear", "vx_km_s", "vy_km_s", "vz_km_s", "temperature_c", "mag"})
    EXPECT_NE(doc.find(std::string("`") + column + "`"), std::string::npos) << column;
}

TEST(OrbitSimulator, SameSeedSameBytes) {
  TempDir tmp("orbit-det");
  for (const char* run : {"a", "b"}) {
    const auto r = run_cli("simulate --preset orbit --frames 2 --validation-points 5 --sky-frames 8 --holdout-frames 3 "
                           "--focal-change-ppm -100 --out " + quote(tmp / run), tmp.path());
    ASSERT_EQ(r.status, 0) << r.all();
  }
  for (const auto& n : entries(tmp / "a")) EXPECT_EQ(read_text(tmp / "a" / n), read_text(tmp / "b" / n)) << n;
  const auto truth = nlohmann::json::parse(read_text(tmp / "a" / "truth.json"));
  EXPECT_EQ(truth["orbit"]["change"]["focal_ppm"], -100.0);
  EXPECT_EQ(truth["orbit"]["frames"].size(), 11u);
}

TEST(OrbitSimulator, RefusesOptionsOutOfRange) {
  TempDir tmp("orbit-bad");
  for (const char* bad : {"--preset orbit --sky-frames 0", "--preset orbit --focal-change-ppm 1e9",
                          "--preset orbit --focal-change-ppm nan", "--preset orbit --holdout-frames -1",
                          "--preset orbit --magnitude-limit 7", "--preset paper --sky-frames 10"}) {
    const auto r = run_cli(std::string("simulate --out ") + quote(tmp / "x") + " " + bad, tmp.path());
    EXPECT_NE(r.status, 0) << bad;
    EXPECT_FALSE(fs::exists(tmp / "x" / "truth.json")) << bad;
  }
  const auto r = run_cli("simulate --out " + quote(tmp / "x") + " --preset paper --sky-frames 10", tmp.path());
  EXPECT_NE(r.all().find("are for the orbit preset, not 'paper'"), std::string::npos) << r.all();
}

}  // namespace
