// Campaign building: lattice, robust averaging, and the bad-input errors.
#include <gtest/gtest.h>

#include <cstdio>
#include <stdexcept>
#include <string>

#include "starcal/ground/core/campaign.hpp"
#include "starcal/ground/fit/calibration_fit.hpp"
#include "starcal/ground/sim/simulator.hpp"

#include <random>

namespace {

using namespace starcal::ground;

std::string lattice_csv(int n_az, int n_el, int frames, double step = 2.0, int skip_node = -1) {
  std::string s = "azimuth_deg,elevation_deg,x_px,y_px\n";
  char b[128];
  for (int a = 0; a < n_az; ++a)
    for (int e = 0; e < n_el; ++e)
      for (int f = 0; f < frames && a * n_el + e != skip_node; ++f) {
        std::snprintf(b, sizeof b, "%g,%g,%g,%g\n", (a - (n_az - 1) / 2.0) * step, (e - (n_el - 1) / 2.0) * step,
                      500.0 + 100 * a + 0.01 * f, 500.0 - 100 * e - 0.01 * f);
        s += b;
      }
  return s;
}

std::string error_of(const std::string& text) {
  try {
    (void)parse_campaign_csv_text(text, "c.csv");
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

TEST(Campaign, FindsLatticeAndAverages) {
  const Campaign c = parse_campaign_csv_text(lattice_csv(4, 3, 3), "c.csv");
  EXPECT_EQ(c.n_az(), 4);
  EXPECT_EQ(c.n_el(), 3);
  EXPECT_EQ(c.present_count(), 12u);
  EXPECT_NEAR(c.node(1, 2).x_px, 600.01, 1e-9);
  EXPECT_NEAR(c.node(1, 2).y_px, 299.99, 1e-9);
  EXPECT_TRUE(c.rejected.empty());
}

TEST(Campaign, NoLattice) {
  const std::string e = error_of("azimuth_deg,elevation_deg,x_px,y_px\n0,0,1,1\n0,0,1,1\n1,0,2,1\n1,0,2,1\n");
  EXPECT_NE(e.find("c.csv:2: no lattice"), std::string::npos) << e;
}

TEST(Campaign, TooFewNodes) {
  // A 3 x 3 lattice with a hole: the lattice is found, but 8 nodes are too few.
  const std::string e = error_of(lattice_csv(3, 3, 2, 2.0, 4));
  EXPECT_NE(e.find("c.csv:2: too few nodes: 8"), std::string::npos) << e;
}

TEST(Campaign, SingleFrameNodeNamesItsLine) {
  std::string s = lattice_csv(3, 3, 2);
  // Remove the second frame of the first node (line 3).
  const auto l2 = s.find("\n") + 1;
  const auto l3 = s.find("\n", l2) + 1;
  const auto l4 = s.find("\n", l3) + 1;
  s.erase(l3, l4 - l3);
  const std::string e = error_of(s);
  EXPECT_NE(e.find("c.csv:2: node (azimuth -2, elevation -2 deg) has a single frame"), std::string::npos) << e;
}

TEST(Campaign, PointOffTheLattice) {
  std::string s = lattice_csv(4, 4, 2);
  s += "0.7,1,550,450\n0.7,1,550,450\n";
  const std::string e = error_of(s);
  EXPECT_NE(e.find("point off the lattice: azimuth 0.7"), std::string::npos) << e;
  EXPECT_NE(e.find("c.csv:34:"), std::string::npos) << e;
}

TEST(Campaign, RobustClipRejectsOutliersOnly) {
  SensorModel sensor = preset_sensor("paper");
  SimulationConfig cfg = preset_config("faults");
  const SimulatedCampaign sim = simulate(sensor, cfg);
  std::vector<std::size_t> lines(sim.campaign.size());
  for (std::size_t k = 0; k < lines.size(); ++k) lines[k] = k + 3;
  const Campaign c = build_campaign(sim.campaign, lines, "sim");
  EXPECT_EQ(c.rejected.size(), 3u);
  EXPECT_EQ(c.present_count(), 98u);
  EXPECT_NEAR(c.noise_x_px, 0.05, 0.005);
  EXPECT_NEAR(c.noise_y_px, 0.05, 0.005);
  SimulationConfig clean = preset_config("paper");
  const SimulatedCampaign sim2 = simulate(sensor, clean);
  std::vector<std::size_t> lines2(sim2.campaign.size(), 1);
  EXPECT_TRUE(build_campaign(sim2.campaign, lines2, "sim").rejected.empty());
}

TEST(Campaign, ValidationGrouping) {
  const std::vector<TurntableRow> rows{{1.5, 2.5, 10, 20}, {1.5, 2.5, 12, 22}, {-3, 4, 5, 6}};
  const std::vector<std::size_t> lines{2, 3, 4};
  const auto pts = group_points(rows, lines);
  ASSERT_EQ(pts.size(), 2u);
  EXPECT_EQ(pts[0].frames, 2);
  EXPECT_DOUBLE_EQ(pts[0].x_px, 11.0);
  EXPECT_EQ(pts[1].line, 4u);
}


// Measured encoder angles: a real turntable logs the angle its encoders
// read, which scatters about the commanded pose. The simulated campaign's
// rows are moved to a jittered pose (Gaussian, sigma per axis) and their
// centroids with them (the star is where the turntable really points), so
// the logged angle is the true one, as on a real turntable.
std::vector<TurntableRow> jittered(const SimulatedCampaign& sim, double sigma_arcsec, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> jitter(0.0, sigma_arcsec / 3600.0);
  std::vector<TurntableRow> rows = sim.campaign;
  for (auto& r : rows) {
    const Eigen::Vector2d commanded = project_turntable(sim.sensor, r.azimuth_deg, r.elevation_deg);
    r.azimuth_deg += jitter(rng);
    r.elevation_deg += jitter(rng);
    const Eigen::Vector2d measured = project_turntable(sim.sensor, r.azimuth_deg, r.elevation_deg);
    r.x_px += measured.x() - commanded.x();
    r.y_px += measured.y() - commanded.y();
  }
  return rows;
}

FitOptions cheap_fit() {
  FitOptions o;
  o.methods = {"polynomial", "zone"};
  return o;
}

struct JitterCase {
  SimulatedCampaign sim;
  std::vector<TurntablePoint> validation;
  std::vector<std::size_t> lines;
};

const JitterCase& jitter_case() {
  static const JitterCase c = [] {
    JitterCase j;
    j.sim = simulate(preset_sensor("paper"), preset_config("paper"));
    for (const auto& r : j.sim.validation) j.validation.push_back({r.azimuth_deg, r.elevation_deg, r.x_px, r.y_px, 1, 0});
    j.lines.resize(j.sim.campaign.size());
    for (std::size_t k = 0; k < j.lines.size(); ++k) j.lines[k] = k + 3;
    return j;
  }();
  return c;
}

AxisFigures zone_validation(const Campaign& c) {
  const CalibrationFit fit = fit_calibration(c, &jitter_case().validation, cheap_fit());
  return fit.method("zone")->validation;
}

TEST(Campaign, MeasuredAnglesThatJitterGroupIntoTheirNodesAndFitLikeCleanOnes) {
  const JitterCase& j = jitter_case();
  const AxisFigures clean = zone_validation(build_campaign(j.sim.campaign, j.lines, "clean.csv"));
  for (const double sigma_arcsec : {0.7, 7.0}) {
    const std::vector<TurntableRow> rows = jittered(j.sim, sigma_arcsec, 11);
    const Campaign c = build_campaign(rows, j.lines, "jittered.csv");
    EXPECT_EQ(c.n_az(), 10);
    EXPECT_EQ(c.n_el(), 10);
    EXPECT_EQ(c.present_count(), 100u);
    EXPECT_TRUE(c.rejected.empty()) << c.rejected.size() << " frames rejected at " << sigma_arcsec << " arcsec";
    // The node's direction is the mean of its rows' measured angles.
    const CampaignNode& n = c.node(3, 7);
    double az = 0.0;
    int frames = 0;
    for (std::size_t k = 0; k < rows.size(); ++k) {
      if (std::abs(rows[k].azimuth_deg - n.azimuth_deg) < 0.5 && std::abs(rows[k].elevation_deg - n.elevation_deg) < 0.5) {
        az += rows[k].azimuth_deg;
        ++frames;
      }
    }
    ASSERT_EQ(frames, 20);
    EXPECT_NEAR(n.azimuth_deg, az / frames, 1e-12);
    const AxisFigures f = zone_validation(c);
    std::printf("pose jitter %.1f arcsec: zone validation 3 sigma %.3f / %.3f arcsec (clean %.3f / %.3f)\n", sigma_arcsec,
                f.x_3sigma_arcsec, f.y_3sigma_arcsec, clean.x_3sigma_arcsec, clean.y_3sigma_arcsec);
    EXPECT_LT(f.x_3sigma_arcsec, 1.1 * clean.x_3sigma_arcsec);
    EXPECT_LT(f.y_3sigma_arcsec, 1.1 * clean.y_3sigma_arcsec);
  }
}

TEST(Campaign, CleanLatticeNodesKeepTheLatticeValuesExactly) {
  const JitterCase& j = jitter_case();
  const Campaign c = build_campaign(j.sim.campaign, j.lines, "clean.csv");
  for (const auto& n : c.nodes) {
    EXPECT_EQ(n.azimuth_deg, c.azimuths_deg[static_cast<std::size_t>(n.ia)]);
    EXPECT_EQ(n.elevation_deg, c.elevations_deg[static_cast<std::size_t>(n.ie)]);
  }
}

TEST(Campaign, JitterTooLargeForTheLatticeIsRefusedWithWhatToDo) {
  const JitterCase& j = jitter_case();
  // 0.4 deg on a 2 deg lattice: the rows of a node spread wider than a
  // quarter of the spacing.
  const std::vector<TurntableRow> rows = jittered(j.sim, 0.4 * 3600.0, 5);
  std::string e;
  try {
    (void)build_campaign(rows, j.lines, "wild.csv");
  } catch (const std::runtime_error& x) {
    e = x.what();
  }
  EXPECT_NE(e.find("wild.csv:"), std::string::npos) << e;
  EXPECT_NE(e.find("derived from the lattice spacing"), std::string::npos) << e;
  EXPECT_NE(e.find("--node-tolerance-deg"), std::string::npos) << e;
}

TEST(Campaign, NodeToleranceCanBeGiven) {
  const JitterCase& j = jitter_case();
  const std::vector<TurntableRow> rows = jittered(j.sim, 7.0, 3);
  CampaignOptions o;
  o.angle_tolerance_deg = 1e-3;  // the fixed tolerance of old: 7 arcsec of scatter breaks it
  std::string e;
  try {
    (void)build_campaign(rows, j.lines, "tight.csv", o);
  } catch (const std::runtime_error& x) {
    e = x.what();
  }
  EXPECT_NE(e.find("as --node-tolerance-deg set"), std::string::npos) << e;
  o.angle_tolerance_deg = 0.1;
  EXPECT_EQ(build_campaign(rows, j.lines, "wide.csv", o).present_count(), 100u);
  // Even 0.7 arcsec of scatter broke the fixed 0.001 deg tolerance of old.
  o.angle_tolerance_deg = 1e-3;
  EXPECT_THROW((void)build_campaign(jittered(j.sim, 0.7, 11), j.lines, "tight.csv", o), std::runtime_error);
}


// A lab's own file: its column names, radians, CRLF line ends.
std::string lab_file(const std::vector<TurntableRow>& rows, double per_degree, const char* eol) {
  std::string s = std::string("# turntable log") + eol + "Frame,AZ,EL,X,Y" + eol;
  char b[160];
  for (std::size_t k = 0; k < rows.size(); ++k) {
    std::snprintf(b, sizeof b, "%zu,%.17g,%.17g,%.10f,%.10f%s", k, rows[k].azimuth_deg * per_degree,
                  rows[k].elevation_deg * per_degree, rows[k].x_px, rows[k].y_px, eol);
    s += b;
  }
  return s;
}

TurntableFormat lab_format(AngleUnit unit) {
  constexpr std::string_view known[] = {"azimuth_deg", "elevation_deg", "x_px", "y_px"};
  TurntableFormat f;
  f.columns = parse_column_names("azimuth_deg=AZ,elevation_deg=EL,x_px=X,y_px=Y", known);
  f.angle_unit = unit;
  return f;
}

TEST(Campaign, OwnColumnNamesRadiansAndCrlfReadLikeTheCampaignColumns) {
  const JitterCase& j = jitter_case();
  const Campaign plain = build_campaign(j.sim.campaign, j.lines, "plain.csv");
  const double pi = 3.14159265358979323846;
  const Campaign lab = parse_campaign_csv_text(lab_file(j.sim.campaign, pi / 180.0, "\r\n"), "lab.csv", {},
                                               lab_format(AngleUnit::radian));
  ASSERT_EQ(lab.nodes.size(), plain.nodes.size());
  for (std::size_t k = 0; k < lab.nodes.size(); ++k) {
    EXPECT_NEAR(lab.nodes[k].azimuth_deg, plain.nodes[k].azimuth_deg, 1e-9);
    EXPECT_NEAR(lab.nodes[k].elevation_deg, plain.nodes[k].elevation_deg, 1e-9);
    EXPECT_NEAR(lab.nodes[k].x_px, plain.nodes[k].x_px, 1e-9);
  }
  const Campaign arcsec = parse_campaign_csv_text(lab_file(j.sim.campaign, 3600.0, "\r\n"), "lab.csv", {},
                                                  lab_format(AngleUnit::arcsecond));
  EXPECT_NEAR(arcsec.node(2, 5).azimuth_deg, plain.node(2, 5).azimuth_deg, 1e-9);
  // CRLF with the campaign's own names: the same nodes, bit for bit.
  const Campaign crlf = parse_campaign_csv_text(lab_file(j.sim.campaign, 1.0, "\r\n"), "lab.csv", {},
                                                lab_format(AngleUnit::degree));
  const Campaign lf = parse_campaign_csv_text(lab_file(j.sim.campaign, 1.0, "\n"), "lab.csv", {},
                                              lab_format(AngleUnit::degree));
  for (std::size_t k = 0; k < lf.nodes.size(); ++k) EXPECT_EQ(crlf.nodes[k].x_px, lf.nodes[k].x_px);
}

TEST(Campaign, RadiansReadAsDegreesAreRefusedWithTheHint) {
  const JitterCase& j = jitter_case();
  std::vector<TurntableRow> rows = j.sim.campaign;
  for (auto& r : rows) {
    r.azimuth_deg *= 3.14159265358979323846 / 180.0;
    r.elevation_deg *= 3.14159265358979323846 / 180.0;
  }
  std::string e;
  try {
    check_angles_in_degrees(rows, j.lines, "rad.csv");
  } catch (const std::runtime_error& x) {
    e = x.what();
  }
  EXPECT_NE(e.find("rad.csv:3: every turntable angle lies within +-0.3 deg"), std::string::npos) << e;
  EXPECT_NE(e.find("--angle-unit rad"), std::string::npos) << e;
  EXPECT_NO_THROW(check_angles_in_degrees(j.sim.campaign, j.lines, "deg.csv"));
}

TEST(Campaign, ColumnNamesSpecIsChecked) {
  constexpr std::string_view known[] = {"x_px", "y_px"};
  EXPECT_EQ(parse_column_names(" x_px = X , y_px=Y", known).in_file("x_px"), "X");
  EXPECT_EQ(parse_column_names("x_px=X", known).in_file("y_px"), "y_px");
  EXPECT_THROW((void)parse_column_names("x_px", known), std::invalid_argument);
  EXPECT_THROW((void)parse_column_names("x_px=", known), std::invalid_argument);
  EXPECT_THROW((void)parse_column_names("azimuth_deg=AZ", known), std::invalid_argument);
  EXPECT_THROW((void)parse_column_names("x_px=A,x_px=B", known), std::invalid_argument);
  EXPECT_THROW((void)parse_angle_unit("grad"), std::invalid_argument);
}

}  // namespace
