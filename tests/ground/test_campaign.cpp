// Campaign building: lattice, robust averaging, and the bad-input errors.
#include <gtest/gtest.h>

#include <cstdio>
#include <stdexcept>
#include <string>

#include "starcal/ground/core/campaign.hpp"
#include "starcal/ground/sim/simulator.hpp"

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

}  // namespace
