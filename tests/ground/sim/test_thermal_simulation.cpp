// The thermal-vacuum simulator: rows that carry their temperature, the
// `thermal` preset's plateau campaigns, validation set and truth law, and the
// guarantee that every other preset writes exactly the bytes it always wrote.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "starcal/ground/core/campaign.hpp"
#include "starcal/ground/core/geometry.hpp"
#include "starcal/ground/io/sha256.hpp"
#include "starcal/ground/io/turntable_rows.hpp"
#include "starcal/ground/sim/simulator.hpp"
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
using starcal::badinput::split;
using starcal::badinput::TempDir;

// A small thermal campaign (4 x 4 lattice, 2 frames, 12 validation points per
// temperature): a fraction of a second.
const std::string kSmall = " --preset thermal --lattice 4 --frames 2 --validation-points 12";

TEST(ThermalRows, RowsWithoutATemperatureGiveTheSameText) {
  const std::vector<sg::TurntableRow> rows{{1.5, -2.25, 100.125, 200.5}, {0, 0, 511.5, 511.5}};
  EXPECT_EQ(sg::rows_to_csv(rows, "c"),
            "# c\nazimuth_deg,elevation_deg,x_px,y_px\n1.5,-2.25,100.1250000000,200.5000000000\n"
            "0,0,511.5000000000,511.5000000000\n");
  EXPECT_TRUE(std::isnan(rows[0].temperature_c));
}

TEST(ThermalRows, RowsWithATemperatureGainALastColumn) {
  std::vector<sg::TurntableRow> rows{{1.5, -2.25, 100.125, 200.5, -19.8125}, {0, 0, 511.5, 511.5, 20.25}};
  EXPECT_EQ(sg::rows_to_csv(rows, "c"),
            "# c\nazimuth_deg,elevation_deg,x_px,y_px,temperature_c\n1.5,-2.25,100.1250000000,200.5000000000,-19.8125\n"
            "0,0,511.5000000000,511.5000000000,20.2500\n");
  rows[1].temperature_c = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW((void)sg::rows_to_csv(rows, "c"), std::invalid_argument);  // some rows with, some without
  rows[0].temperature_c = std::numeric_limits<double>::quiet_NaN();
  rows[1].temperature_c = 20.0;
  EXPECT_THROW((void)sg::rows_to_csv(rows, "c"), std::invalid_argument);
  rows[0].temperature_c = std::numeric_limits<double>::infinity();
  EXPECT_THROW((void)sg::rows_to_csv(rows, "c"), std::invalid_argument);
}

// Every preset that existed before rows carried a temperature writes the same
// bytes as the simulator of that time (the SHA-256 list it wrote).
TEST(ThermalSimulator, OtherPresetsWriteTheBytesTheyAlwaysWrote) {
  std::ifstream list(fs::path(STARCAL_SOURCE_DIR) / "tests/ground/data/simulate_presets.sha256");
  ASSERT_TRUE(list.good());
  std::string options;
  std::map<std::string, std::map<std::string, std::string>> expected;  // preset -> file -> hash
  for (std::string line; std::getline(list, line);) {
    if (line.rfind("# options:", 0) == 0) options = line.substr(10);
    if (line.empty() || line[0] == '#') continue;
    const std::string hash = line.substr(0, 64);
    const std::string name = line.substr(66);
    expected[name.substr(0, name.find('/'))][name.substr(name.find('/') + 1)] = hash;
  }
  ASSERT_FALSE(options.empty());
  for (const std::string& preset : sg::preset_names()) {
    // The thermal, orbit and field_noise presets came later (their own tests check them).
    if (preset != "thermal" && preset != "orbit" && preset != "field_noise") EXPECT_EQ(expected.count(preset), 1u) << preset << " is not in the list";
  }
  EXPECT_EQ(expected.count("default"), 1u);
  TempDir tmp("sim-bytes");
  for (const auto& [preset, files] : expected) {
    SCOPED_TRACE(preset);
    const fs::path out = tmp / preset;
    const std::string args = preset == "default" ? "" : " --preset " + preset + options;
    const auto r = run_cli("simulate --out " + quote(out) + args, tmp.path());
    ASSERT_EQ(r.status, 0) << r.all();
    std::vector<std::string> names = entries(out);
    std::sort(names.begin(), names.end());
    std::vector<std::string> want;
    for (const auto& [file, hash] : files) want.push_back(file);
    EXPECT_EQ(joined(names), joined(want));
    for (const auto& [file, hash] : files) {
      EXPECT_EQ(sg::sha256_hex(std::string_view(read_text(out / file))), hash) << file;
      EXPECT_EQ(read_text(out / file).find("temperature_c"), std::string::npos) << file;
    }
  }
}

TEST(ThermalSimulator, FileNamesSayTheTemperature) {
  EXPECT_EQ(sg::thermal_campaign_file_name(-20), "campaign_m20c.csv");
  EXPECT_EQ(sg::thermal_campaign_file_name(0), "campaign_p00c.csv");
  EXPECT_EQ(sg::thermal_campaign_file_name(5), "campaign_p05c.csv");
  EXPECT_EQ(sg::thermal_campaign_file_name(60), "campaign_p60c.csv");
  EXPECT_EQ(sg::thermal_campaign_file_name(-100), "campaign_m100c.csv");
}

TEST(ThermalSimulator, SameSeedSameBytesOtherSeedOtherRows) {
  TempDir tmp("sim-thermal-det");
  for (const char* run : {"a", "b"}) {
    const auto r = run_cli("simulate --out " + quote(tmp / run) + kSmall + " --seed 5 --scan --scan-steps 2 --scan-frames 2",
                           tmp.path());
    ASSERT_EQ(r.status, 0) << r.all();
  }
  ASSERT_EQ(run_cli("simulate --out " + quote(tmp / "c") + kSmall + " --seed 6", tmp.path()).status, 0);
  std::vector<std::string> names = entries(tmp / "a");
  std::sort(names.begin(), names.end());
  EXPECT_EQ(joined(names), "campaign_m20c.csv, campaign_p20c.csv, campaign_p60c.csv, scan.csv, truth.json, validation.csv");
  for (const auto& n : names) EXPECT_EQ(read_text(tmp / "a" / n), read_text(tmp / "b" / n)) << n;
  for (const char* n : {"campaign_m20c.csv", "campaign_p20c.csv", "campaign_p60c.csv", "validation.csv"}) {
    // The first comment line names the seed; the rows must differ too.
    const auto a = lines_of(read_text(tmp / "a" / n)), c = lines_of(read_text(tmp / "c" / n));
    ASSERT_EQ(a.size(), c.size()) << n;
    EXPECT_NE(a[2], c[2]) << n;
  }
}

/// The value of `column` in every data row of a simulated CSV.
std::vector<double> column(const std::string& text, const std::string& name) {
  const auto lines = lines_of(text);
  const auto header = split(lines.at(1));
  const auto at = std::find(header.begin(), header.end(), name);
  if (at == header.end()) return {};
  std::vector<double> v;
  for (std::size_t k = 2; k < lines.size(); ++k) v.push_back(std::stod(split(lines[k]).at(at - header.begin())));
  return v;
}

TEST(ThermalSimulator, RowsCarryThePlateauTemperatureWithinTheJitter) {
  TempDir tmp("sim-thermal-rows");
  ASSERT_EQ(run_cli("simulate --out " + quote(tmp / "s") + kSmall, tmp.path()).status, 0);
  const std::map<std::string, double> plateau{{"campaign_m20c.csv", -20}, {"campaign_p20c.csv", 20},
                                              {"campaign_p60c.csv", 60}};
  for (const auto& [file, t] : plateau) {
    const std::string text = read_text(tmp / "s" / file);
    EXPECT_EQ(lines_of(text).at(1), "azimuth_deg,elevation_deg,x_px,y_px,temperature_c") << file;
    const auto temps = column(text, "temperature_c");
    ASSERT_EQ(temps.size(), 4u * 4u * 2u) << file;
    const auto [lo, hi] = std::minmax_element(temps.begin(), temps.end());
    EXPECT_GE(*lo, t - 0.3) << file;
    EXPECT_LE(*hi, t + 0.3) << file;
    EXPECT_GT(*hi - *lo, 0.05) << file << ": no jitter";
    // The campaign reader takes the file as it takes any campaign.
    const sg::Campaign c = sg::read_campaign_csv(tmp / "s" / file, {});
    EXPECT_EQ(c.present_count(), 16u) << file;
  }
  const auto temps = column(read_text(tmp / "s" / "validation.csv"), "temperature_c");
  ASSERT_EQ(temps.size(), 36u);
  for (std::size_t k = 0; k < temps.size(); ++k) {
    const double nominal = k < 12 ? 0.0 : k < 24 ? 20.0 : 40.0;
    EXPECT_LE(std::abs(temps[k] - nominal), 0.3) << "row " << k;
  }
}

TEST(ThermalSimulator, TruthFollowsTheLaw) {
  TempDir tmp("sim-thermal-truth");
  ASSERT_EQ(run_cli("simulate --out " + quote(tmp / "s") + kSmall, tmp.path()).status, 0);
  const auto j = nlohmann::json::parse(read_text(tmp / "s" / "truth.json"));
  const sg::SensorModel paper = sg::preset_sensor("paper");
  // The reference is the paper preset's sensor at 20 °C.
  EXPECT_EQ(j["intrinsics"]["f_px"].get<double>(), paper.intrinsics.f_px);
  EXPECT_EQ(j["distortion"]["k1"].get<double>(), paper.distortion.k1);
  const auto& law = j["thermal"]["law"];
  EXPECT_EQ(law["reference_c"], 20.0);
  EXPECT_EQ(law["f_ppm_per_c"], 25.0);
  EXPECT_EQ(law["x0_px_per_c"], 0.04);
  EXPECT_EQ(law["y0_px_per_c"], -0.03);
  EXPECT_EQ(law["k1_fraction_per_c"], 0.004);
  const double f20 = paper.intrinsics.f_px, x020 = paper.intrinsics.x0_px, y020 = paper.intrinsics.y0_px;
  const double k120 = paper.distortion.k1;
  auto expect_at = [&](const nlohmann::json& e, double t) {
    SCOPED_TRACE(t);
    EXPECT_EQ(e["temperature_c"].get<double>(), t);
    const double dt = t - 20.0;
    EXPECT_NEAR(e["f_px"].get<double>(), f20 * (1.0 + 25e-6 * dt), 1e-9);
    EXPECT_NEAR(e["x0_px"].get<double>(), x020 + 0.04 * dt, 1e-9);
    EXPECT_NEAR(e["y0_px"].get<double>(), y020 - 0.03 * dt, 1e-9);
    EXPECT_NEAR(e["k1"].get<double>(), k120 * (1.0 + 0.004 * dt), 1e-12);
  };
  const auto& plateaus = j["thermal"]["plateaus"];
  ASSERT_EQ(plateaus.size(), 3u);
  const double pt[] = {-20, 20, 60};
  const char* files[] = {"campaign_m20c.csv", "campaign_p20c.csv", "campaign_p60c.csv"};
  for (int k = 0; k < 3; ++k) {
    expect_at(plateaus[k], pt[k]);
    EXPECT_EQ(plateaus[k]["file"], files[k]);
    EXPECT_EQ(plateaus[k]["rows"], 32);
  }
  // f at 60 °C is 1.001 f(20 °C): 40 °C at 25 ppm/°C.
  EXPECT_NEAR(plateaus[2]["f_px"].get<double>() / f20, 1.001, 1e-12);
  const auto& validation = j["thermal"]["validation"];
  ASSERT_EQ(validation.size(), 3u);
  const double vt[] = {0, 20, 40};
  for (int k = 0; k < 3; ++k) {
    expect_at(validation[k], vt[k]);
    EXPECT_EQ(validation[k]["first_row"], 12 * k);
    EXPECT_EQ(validation[k]["rows"], 12);
  }
  const auto& rows = j["validation_true_direction"];
  ASSERT_EQ(rows.size(), 36u);
  const auto temps = column(read_text(tmp / "s" / "validation.csv"), "temperature_c");
  for (std::size_t k = 0; k < rows.size(); ++k) {
    EXPECT_NEAR(rows[k]["temperature_c"].get<double>(), temps[k], 5e-5) << k;  // the CSV has 4 decimals
    EXPECT_EQ(rows[k]["nominal_temperature_c"].get<double>(), vt[k / 12]) << k;
  }
}

// Without noise, each centroid is exactly the sensor's at the row's own
// temperature (not at the plateau's nominal one), and it moves as the law says.
TEST(ThermalSimulator, EachRowIsImagedAtItsOwnTemperature) {
  sg::SensorModel s = sg::preset_sensor("thermal");
  s.distortion.noise_px = 0.0;
  sg::SimulationConfig cfg = sg::preset_config("thermal");
  cfg.lattice = 3;
  cfg.frames = 3;
  cfg.validation_points = 4;
  const sg::ThermalSimulation sim = sg::simulate_thermal(s, cfg);
  ASSERT_EQ(sim.plateaus.size(), 3u);
  for (std::size_t p = 0; p < 3; ++p) {
    for (const auto& r : sim.plateaus[p]) {
      EXPECT_LE(std::abs(r.temperature_c - sim.plateau_c[p]), 0.3);
      const Eigen::Vector2d q =
          sg::project_turntable(sg::sensor_at_temperature(s, r.temperature_c), r.azimuth_deg, r.elevation_deg);
      EXPECT_NEAR(r.x_px, q.x(), 1e-9);
      EXPECT_NEAR(r.y_px, q.y(), 1e-9);
    }
  }
  const Eigen::Matrix3d a = sg::alignment_matrix(s.alignment);
  for (std::size_t k = 0; k < sim.validation.size(); ++k) {
    const auto& r = sim.validation[k];
    const Eigen::Vector3d w = a * sg::turntable_direction(r.azimuth_deg * sg::kDegToRad, r.elevation_deg * sg::kDegToRad);
    EXPECT_NEAR((w - sim.validation_true_direction[k]).norm(), 0.0, 1e-12);
    const Eigen::Vector2d q = sg::project(sg::sensor_at_temperature(s, r.temperature_c), w);
    EXPECT_NEAR(r.x_px, q.x(), 1e-9);
    EXPECT_NEAR(r.y_px, q.y(), 1e-9);
  }
  // The principal point moves by 0.04 / -0.03 px per °C: on the axis, the
  // image of the boresight 80 °C apart differs by 3.2 / -2.4 px (plus the
  // focal length's and the distortion's small share off the exact axis).
  const sg::SensorModel cold = sg::sensor_at_temperature(s, -20), hot = sg::sensor_at_temperature(s, 60);
  EXPECT_NEAR(hot.intrinsics.x0_px - cold.intrinsics.x0_px, 3.2, 1e-9);
  EXPECT_NEAR(hot.intrinsics.y0_px - cold.intrinsics.y0_px, -2.4, 1e-9);
  EXPECT_FALSE(hot.thermal.enabled);
  // A sensor without a law is the same at every temperature.
  const sg::SensorModel paper = sg::preset_sensor("paper");
  EXPECT_EQ(sg::sensor_at_temperature(paper, 80).intrinsics.f_px, paper.intrinsics.f_px);
}

// Each temperature's rows come from its own stream: leaving out a plateau or
// a validation temperature leaves the others' rows as they were.
TEST(ThermalSimulator, ATemperatureDependsOnTheSeedAndItselfAlone) {
  sg::SensorModel s = sg::preset_sensor("thermal");
  sg::SimulationConfig cfg = sg::preset_config("thermal");
  cfg.lattice = 3;
  cfg.frames = 2;
  cfg.validation_points = 5;
  const sg::ThermalSimulation all = sg::simulate_thermal(s, cfg);
  cfg.plateau_c = {60, 20};  // sorted by the simulator
  cfg.validation_c = {40};
  const sg::ThermalSimulation some = sg::simulate_thermal(s, cfg);
  ASSERT_EQ(some.plateau_c, (std::vector<int>{20, 60}));
  auto same = [](const std::vector<sg::TurntableRow>& a, const std::vector<sg::TurntableRow>& b) {
    return sg::rows_to_csv(a, "") == sg::rows_to_csv(b, "");
  };
  EXPECT_TRUE(same(all.plateaus[1], some.plateaus[0]));
  EXPECT_TRUE(same(all.plateaus[2], some.plateaus[1]));
  EXPECT_TRUE(same(std::vector<sg::TurntableRow>(all.validation.begin() + 10, all.validation.end()), some.validation));
  EXPECT_FALSE(same(all.plateaus[0], all.plateaus[1]));
}

TEST(ThermalSimulator, TemperatureOptionsAreChecked) {
  TempDir tmp("sim-thermal-options");
  const fs::path out = tmp / "s";
  auto refused = [&](const std::string& args, const std::string& words) {
    SCOPED_TRACE(args);
    const auto r = run_cli("simulate --out " + quote(out) + args, tmp.path());
    EXPECT_NE(r.status, 0) << r.all();
    EXPECT_LT(r.status, 128) << r.all();
    EXPECT_NE(r.errors.find(words), std::string::npos) << r.errors;
    EXPECT_FALSE(fs::exists(out)) << "wrote " << joined(entries(out));
  };
  refused(" --temperatures 0,40", "for the thermal preset");
  refused(" --preset physical --validation-temperatures 10", "for the thermal preset");
  refused(kSmall + " --temperatures 20,22", "less than 5");
  refused(kSmall + " --validation-temperatures=-3,0", "less than 5");
  refused(kSmall + " --temperatures 20,151", "whole number in [-100, 150]");
  refused(kSmall + " --temperatures 20.5", "whole number");
  refused(kSmall + " --validation-temperatures nan", "whole number");
  // Other plateaus: one file each, named by the temperature, in order.
  const auto r = run_cli("simulate --out " + quote(out) + kSmall + " --temperatures=-5,30 --validation-temperatures 10",
                         tmp.path());
  ASSERT_EQ(r.status, 0) << r.all();
  std::vector<std::string> names = entries(out);
  std::sort(names.begin(), names.end());
  EXPECT_EQ(joined(names), "campaign_m05c.csv, campaign_p30c.csv, truth.json, validation.csv");
  EXPECT_EQ(column(read_text(out / "validation.csv"), "temperature_c").size(), 12u);
}

}  // namespace
