// The ground fit of the temperature model: temperature columns and plateau
// grouping, the byte-identical path without temperatures, the regression,
// and the accuracy bars at validation temperatures between the plateaus.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "support/report_keys.hpp"
#include "starcal/ground/core/thermal_plateaus.hpp"
#include "starcal/ground/fit/fit_command.hpp"
#include "starcal/ground/fit/thermal_report.hpp"
#include "starcal/ground/sim/simulator.hpp"
#include "starcal/ground/table/table_writer.hpp"
#include "support/cli_contract.hpp"
#include "starcal/flight/runtime.hpp"
#include "starcal/flight/fixed_convert.hpp"

namespace {

using namespace starcal::ground;
using starcal::badinput::read_bytes;
using starcal::badinput::read_text;
using starcal::badinput::TempDir;
using starcal::badinput::write_text;
namespace fs = std::filesystem;

SimulatedCampaign simulate_paper(std::uint64_t seed, int frames, int validation_points) {
  SimulationConfig c = preset_config("paper");
  c.seed = seed;
  c.frames = frames;
  c.validation_points = validation_points;
  return simulate(preset_sensor("paper"), c);
}

/// CSV text of rows, with a temperature_c column when `t` is finite.
std::string csv_of(const std::vector<TurntableRow>& rows, double t) {
  const bool with_t = std::isfinite(t);
  std::string out = "# simulated\nazimuth_deg,elevation_deg,x_px,y_px";
  out += with_t ? ",temperature_c\n" : "\n";
  char b[160];
  for (const auto& r : rows) {
    std::snprintf(b, sizeof b, "%.12g,%.12g,%.10f,%.10f", r.azimuth_deg, r.elevation_deg, r.x_px, r.y_px);
    out += b;
    if (with_t) {
      std::snprintf(b, sizeof b, ",%.6g", t);
      out += b;
    }
    out += "\n";
  }
  return out;
}

FitCommandOptions cheap(const fs::path& dir) {
  FitCommandOptions o;
  o.table = dir / "t.bin";
  o.report = dir / "r.json";
  o.fit.methods = {"polynomial", "zone"};
  return o;
}

// ---- inputs -------------------------------------------------------------------

std::string frames_text(const std::vector<double>& temps) {
  std::string s = "azimuth_deg,elevation_deg,x_px,y_px,temperature_c\n";
  for (double t : temps) s += "0,0,511,511," + std::to_string(t) + "\n";
  return s;
}

std::vector<Plateau> plateaus_of(const std::string& text) {
  const TemperatureRows rows = parse_temperature_rows_text(text, "c.csv");
  return group_plateaus(std::span<const TemperatureRows>(&rows, 1));
}

TEST(ThermalPlateaus, GroupsByGapsAndRefusesSpreadWithoutAGap) {
  const auto p = plateaus_of(frames_text({20.0, -20.5, 21.0, -19.5, 60.0}));
  ASSERT_EQ(p.size(), 3u);
  EXPECT_DOUBLE_EQ(p[0].temperature_c, -20.0);
  EXPECT_DOUBLE_EQ(p[1].temperature_c, 20.5);
  EXPECT_EQ(p[1].lines, (std::vector<std::size_t>{2, 4}));
  EXPECT_EQ(p[2].rows.size(), 1u);
  // 20, 22, 24: no gap of 5 degC, a spread of 4: refused at the row that breaks it.
  try {
    plateaus_of(frames_text({20.0, 22.0, 24.0}));
    FAIL() << "accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("c.csv:4: temperature_c 24"), std::string::npos) << e.what();
  }
}

TEST(ThermalPlateaus, PlateauWidthIsAnOption) {
  // 20, 22.5: a spread of 2.5 degC and no gap of 5: refused at the default 2 degC width ...
  const TemperatureRows rows = parse_temperature_rows_text(frames_text({20.0, 22.5, 60.0}), "c.csv");
  try {
    (void)group_plateaus(std::span<const TemperatureRows>(&rows, 1));
    FAIL() << "accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("spans at most 2 degC (--plateau-width-c)"), std::string::npos) << e.what();
  }
  // ... one plateau at 3 degC.
  const auto p = group_plateaus(std::span<const TemperatureRows>(&rows, 1), 3.0);
  ASSERT_EQ(p.size(), 2u);
  EXPECT_DOUBLE_EQ(p[0].temperature_c, 21.25);
}

TEST(ThermalPlateaus, RefusesOutOfRangeAndNonNumbersAtTheirLine) {
  for (const std::string bad : {"151", "-100.5", "nan", "inf", "abc", ""}) {
    const std::string text = "azimuth_deg,elevation_deg,x_px,y_px,temperature_c\n0,0,1,1,20\n0,0,1,1," + bad + "\n";
    try {
      parse_temperature_rows_text(text, "c.csv");
      FAIL() << bad;
    } catch (const std::runtime_error& e) {
      EXPECT_EQ(std::string(e.what()).rfind("c.csv:3: column 'temperature_c'", 0), 0u) << e.what();
    }
  }
}

TEST(ThermalPlateaus, RefusesFilesWithAndWithoutTheColumn) {
  std::vector<TemperatureRows> files{parse_temperature_rows_text(frames_text({20.0}), "a.csv"),
                                     parse_temperature_rows_text("azimuth_deg,elevation_deg,x_px,y_px\n0,0,1,1\n", "b.csv")};
  try {
    group_plateaus(files);
    FAIL() << "accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(std::string(e.what()).rfind("b.csv:2: no temperature_c column, but a.csv has one", 0), 0u) << e.what();
  }
  files[0] = files[1];
  files[0].source = "c.csv";
  EXPECT_THROW(group_plateaus(files), std::runtime_error);  // two files, no temperatures
}

// ---- without temperatures: the table as before ---------------------------------

TEST(ThermalFit, WithoutTemperatureColumnTheTableIsTheSingleTemperatureOne) {
  TempDir d("thermal-plain");
  const SimulatedCampaign sim = simulate_paper(7, 4, 40);
  write_text(d / "plain.csv", csv_of(sim.campaign, NAN));
  write_text(d / "warm.csv", csv_of(sim.campaign, 20.0));
  write_text(d / "v.csv", csv_of(sim.validation, NAN));
  // The unchanged path: read, fit, pack.
  std::vector<TurntablePoint> v = read_validation_csv(d / "v.csv");
  FitOptions fo;
  fo.methods = {"polynomial", "zone"};
  const auto expected = pack_table(fit_calibration(read_campaign_csv(d / "plain.csv"), &v, fo).model,
                                   starcal::common::ScalarKind::kF64);
  for (const char* name : {"plain.csv", "warm.csv"}) {
    FitCommandOptions o = cheap(d.path());
    o.campaign = d / name;
    o.validation = d / "v.csv";
    const auto r = run_fit_command(o);
    EXPECT_EQ(read_bytes(d / "t.bin"), expected) << name;
    EXPECT_FALSE(r.thermal.has_value());
    EXPECT_FALSE(r.report.contains("thermal"));
  }
}

// ---- the temperature model --------------------------------------------------

/// The thermal preset, smaller: campaigns at -20, 20, 60 degC (6 frames per
/// node), one validation file at 0, 20, 40 degC (150 points each).
struct ThermalCase {
  TempDir dir{"thermal"};
  FitCommandResult result;
  ThermalCase() {
    SimulationConfig cfg = preset_config("thermal");
    cfg.frames = 6;
    cfg.validation_points = 150;
    const ThermalSimulation sim = simulate_thermal(preset_sensor("thermal"), cfg);
    std::vector<fs::path> campaigns;
    for (std::size_t k = 0; k < sim.plateau_c.size(); ++k) {
      campaigns.push_back(dir / ("c" + std::to_string(k) + ".csv"));
      write_text(campaigns.back(), rows_to_csv(sim.plateaus[k], "plateau"));
    }
    write_text(dir / "v.csv", rows_to_csv(sim.validation, "validation"));
    FitCommandOptions o = cheap(dir.path());
    o.campaigns = campaigns;
    o.validation = dir / "v.csv";
    result = run_fit_command(o);
  }
};

const ThermalCase& thermal_case() {
  static const ThermalCase c;
  return c;
}

TEST(ThermalFit, BarsAtTheValidationTemperatures) {
  const auto& r = thermal_case().result;
  ASSERT_TRUE(r.thermal.has_value());
  const ThermalFit& t = *r.thermal;
  ASSERT_EQ(t.plateaus.size(), 3u);
  EXPECT_EQ(t.reference, 1u);
  ASSERT_EQ(t.by_temperature.size(), 3u);
  const TemperatureFigures* own = nullptr;
  for (const auto& b : t.by_temperature) {
    if (std::abs(b.temperature_c - 20.0) < 0.5) own = &b;  // the rows' mean, jittered by +-0.3 degC
  }
  ASSERT_NE(own, nullptr);
  for (const auto& b : t.by_temperature) {
    std::printf("%6.1f degC: zone_thermal %.2f / %.2f  single table %.2f / %.2f  (own %.2f / %.2f)\n", b.temperature_c,
                b.zone_thermal.x_3sigma_arcsec, b.zone_thermal.y_3sigma_arcsec, b.zone.x_3sigma_arcsec,
                b.zone.y_3sigma_arcsec, own->zone.x_3sigma_arcsec, own->zone.y_3sigma_arcsec);
    ASSERT_TRUE(b.zone_thermal.has_3sigma());
    if (&b == own) continue;
    EXPECT_LE(b.zone_thermal.x_3sigma_arcsec, 0.4 * b.zone.x_3sigma_arcsec) << b.temperature_c;
    EXPECT_LE(b.zone_thermal.y_3sigma_arcsec, 0.4 * b.zone.y_3sigma_arcsec) << b.temperature_c;
    EXPECT_LE(b.zone_thermal.x_3sigma_arcsec, 1.15 * own->zone.x_3sigma_arcsec) << b.temperature_c;
    EXPECT_LE(b.zone_thermal.y_3sigma_arcsec, 1.15 * own->zone.y_3sigma_arcsec) << b.temperature_c;
  }
}


TEST(ThermalFit, ReportCarriesTheModelAndEveryKeyIsDocumented) {
  const auto& r = thermal_case().result;
  ASSERT_TRUE(r.thermal.has_value());
  const nlohmann::json& j = r.report;
  ASSERT_TRUE(j.contains("thermal"));
  EXPECT_EQ(j["thermal"]["plateaus"].size(), 3u);
  EXPECT_EQ(j["thermal"]["parameters"].size(), 21u);
  EXPECT_EQ(j["thermal"]["order"], 1);
  // Three plateaus, two coefficients: standard errors exist; the quadratic cannot be checked without one.
  EXPECT_TRUE(j["thermal"]["parameters"][0]["d1_standard_error"].is_number());
  EXPECT_FALSE(j["thermal"]["leave_one_plateau_out"][1]["available"].get<bool>());
  EXPECT_TRUE(j["thermal"]["leave_one_plateau_out"][0]["pooled"]["x_3sigma_arcsec"].is_number());
  EXPECT_EQ(j["methods"]["zone_thermal"]["validation"]["by_temperature"].size(), 3u);
  EXPECT_EQ(j["methods"]["zone"]["validation"]["by_temperature"].size(), 3u);
  // The focal length grows by 25 ppm/degC; the fitted f also carries the
  // core's share of the radial term (k1 changes with T too), so its slope
  // is that within 10 %, and the x0, y0 slopes within 0.01 px/degC.
  namespace thp = starcal::common::thp;
  const double f = r.thermal->model.intrinsics.f_px;
  EXPECT_NEAR(r.thermal->regression.d1[thp::kF], 25e-6 * f, 0.1 * 25e-6 * f);
  EXPECT_NEAR(r.thermal->regression.d1[thp::kX0], 0.04, 0.01);
  EXPECT_NEAR(r.thermal->regression.d1[thp::kY0], -0.03, 0.01);
  EXPECT_EQ(r.thermal->model.thermal->order, 1);
  EXPECT_NEAR(r.thermal->model.thermal->reference_c, 20.0, 0.3);
  std::vector<std::string> paths;
  starcal::test::key_paths(j, "", paths);
  const std::string doc = read_text(fs::path(STARCAL_SOURCE_DIR) / "docs" / "conventions.md");
  std::size_t checked = 0;
  for (const auto& p : paths) {
    if (p.rfind("thermal", 0) != 0 && p.find("by_temperature") == std::string::npos) continue;
    ++checked;
    EXPECT_NE(doc.find("`" + p + "`"), std::string::npos) << "docs/conventions.md lacks `" << p << "`";
  }
  EXPECT_GT(checked, 40u);
}

// A sub-pixel scan with several plateaus: the S-curve is fitted on the
// reference plateau's campaign, removed from every plateau and validation
// point before the temperature model, and the table carries both blocks.
// The preset's centroider is the paper's, whose S-curve is small: this checks
// that the combination works and that the temperature bars still hold, not
// an S-curve gain.
template <typename Scalar>
bool decodes_with_both_blocks(const std::vector<std::uint8_t>& bytes) {
  auto t = std::make_unique<starcal::flight::CoefficientTable<Scalar, 32, 32>>();
  const auto st = starcal::flight::decode_table(bytes.data(), bytes.size(), *t);
  EXPECT_EQ(st, starcal::common::TableStatus::kOk);
  return st == starcal::common::TableStatus::kOk && t->scurve.bins != 0 && t->thermal.order != 0;
}

TEST(ThermalFit, ScanCombinesWithThePlateaus) {
  const auto& c = thermal_case();
  const SensorModel sensor = preset_sensor("thermal");
  SimulationConfig cfg = preset_config("thermal");
  cfg.frames = 6;
  cfg.validation_points = 150;
  ScanConfig sc;
  sc.frames = 4;
  SimulatedScan scan = simulate_scan(sensor, cfg, sc);
  for (auto& row : scan.rows) row.temperature_c = sensor.thermal.reference_c;  // as `simulate --scan` writes it
  TempDir out("thermal-scan");
  write_text(out / "scan.csv", rows_to_csv(scan.rows, "scan"));
  FitCommandOptions o = cheap(out.path());
  o.campaigns = {c.dir / "c0.csv", c.dir / "c1.csv", c.dir / "c2.csv"};
  o.validation = c.dir / "v.csv";
  o.scurve_scan = out / "scan.csv";
  const FitCommandResult r = run_fit_command(o);
  ASSERT_TRUE(r.thermal.has_value());
  ASSERT_TRUE(r.scurve.has_value());
  const CalibrationModel& m = r.thermal->model;
  ASSERT_TRUE(m.scurve.has_value());
  ASSERT_TRUE(m.thermal.has_value());
  EXPECT_GT(m.scurve->bins, 0);
  for (auto kind : {starcal::common::ScalarKind::kF64, starcal::common::ScalarKind::kF32,
                    starcal::common::ScalarKind::kFixed}) {
    const auto bytes = pack_table(m, kind);
    EXPECT_TRUE(decodes_with_both_blocks<double>(bytes));
    EXPECT_TRUE(decodes_with_both_blocks<float>(bytes));
    EXPECT_TRUE(decodes_with_both_blocks<starcal::flight::FixedPx>(bytes));
  }
  EXPECT_EQ(read_bytes(out / "t.bin"), pack_table(m, starcal::common::ScalarKind::kF64));
  // The scan's S-curve is the reference plateau's, fitted as with one campaign.
  EXPECT_EQ(r.thermal->reference, 1u);
  const nlohmann::json& j = r.report;
  EXPECT_TRUE(j["scurve"]["sites"].is_array());
  EXPECT_EQ(j["scurve"]["sites"].size(), 5u);
  EXPECT_TRUE(j["scurve"]["held_out_rms_px"].is_number());
  EXPECT_TRUE(j["thermal"]["scurve_note"].is_string());
  EXPECT_NE(j["methods"]["zone_thermal"]["description"].get<std::string>().find("S-curve"), std::string::npos);
  EXPECT_EQ(j["table"]["contents"], "zone division + temperature model + S-curve");
  // methods.zone stays the single reference table on uncorrected centroids.
  const auto& plain = c.result.report["methods"]["zone"]["validation"];
  EXPECT_EQ(j["methods"]["zone"]["validation"]["x_3sigma_arcsec"], plain["x_3sigma_arcsec"]);
  for (const auto& b : r.thermal->by_temperature) {
    std::printf("%6.1f degC: zone_thermal + S-curve %.2f / %.2f  single table %.2f / %.2f\n", b.temperature_c,
                b.zone_thermal.x_3sigma_arcsec, b.zone_thermal.y_3sigma_arcsec, b.zone.x_3sigma_arcsec,
                b.zone.y_3sigma_arcsec);
    ASSERT_TRUE(b.zone_thermal.has_3sigma());
    if (std::abs(b.temperature_c - 20.0) < 0.5) continue;
    EXPECT_LE(b.zone_thermal.x_3sigma_arcsec, 0.4 * b.zone.x_3sigma_arcsec) << b.temperature_c;
    EXPECT_LE(b.zone_thermal.y_3sigma_arcsec, 0.4 * b.zone.y_3sigma_arcsec) << b.temperature_c;
  }
  // inspect shows both blocks and loads the table.
  const auto cli = starcal::badinput::run_cli("inspect " + starcal::badinput::quote(out / "t.bin"), out.path());
  ASSERT_EQ(cli.status, 0) << cli.all();
  EXPECT_NE(cli.all().find("(S-curve)"), std::string::npos) << cli.all();
  EXPECT_NE(cli.all().find("(temperature model)"), std::string::npos) << cli.all();
  // Every key the combination adds or changes is documented (the scurve
  // section is the single-campaign one, documented as a whole).
  std::vector<std::string> paths;
  starcal::test::key_paths(j, "", paths);
  const std::string doc = read_text(fs::path(STARCAL_SOURCE_DIR) / "docs" / "conventions.md");
  std::size_t checked = 0;
  for (const auto& p : paths) {
    if (p.rfind("thermal", 0) != 0 && p.rfind("methods", 0) != 0 && p.rfind("table", 0) != 0) continue;
    ++checked;
    EXPECT_NE(doc.find("`" + p + "`"), std::string::npos) << "docs/conventions.md lacks `" << p << "`";
  }
  EXPECT_GT(checked, 40u);
}

TEST(ThermalFit, TwoPlateausGiveALinearModelWithoutStandardErrors) {
  const auto& c = thermal_case();
  TempDir out("thermal-two");
  FitCommandOptions o = cheap(out.path());
  o.campaigns = {c.dir / "c0.csv", c.dir / "c2.csv"};  // -20 and 60 degC
  o.validation = c.dir / "v.csv";
  const auto r = run_fit_command(o);
  ASSERT_TRUE(r.thermal.has_value());
  EXPECT_EQ(r.thermal->plateaus.size(), 2u);
  EXPECT_DOUBLE_EQ(r.thermal->model.thermal->reference_c, r.thermal->plateaus[r.thermal->reference].temperature_c);
  EXPECT_EQ(r.thermal->model.thermal->order, 1);
  EXPECT_FALSE(r.thermal->regression.has_standard_errors);
  const auto& j = r.report["thermal"];
  EXPECT_TRUE(j["parameters"][0]["d1_standard_error"].is_null());
  EXPECT_NE(j["standard_errors_note"].get<std::string>().find("null"), std::string::npos);
  EXPECT_FALSE(j["leave_one_plateau_out"][0]["available"].get<bool>());
  // Between the plateaus the model still beats the single table by far.
  for (const auto& b : r.thermal->by_temperature) {
    if (std::abs(b.temperature_c - 20.0) > 1.0 && std::abs(b.temperature_c + 20.0) > 1.0) {
      EXPECT_LT(b.zone_thermal.x_3sigma_arcsec, 0.5 * b.zone.x_3sigma_arcsec) << b.temperature_c;
    }
  }
  // Without a validation set: refused, naming the campaign and what is missing.
  o.validation.clear();
  try {
    run_fit_command(o);
    FAIL() << "accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("needs --validation with a temperature_c column"), std::string::npos) << e.what();
  }
}

TEST(ThermalFit, ValidationOutsideTheCalibratedRangeIsMarkedAndCounted) {
  // Plateaus 20 and 60 degC: the validation plateau at 0 degC lies outside
  // the calibrated range, where the model is extrapolated.
  const auto& c = thermal_case();
  TempDir out("thermal-outside");
  FitCommandOptions o = cheap(out.path());
  o.campaigns = {c.dir / "c1.csv", c.dir / "c2.csv"};
  o.validation = c.dir / "v.csv";
  const auto r = run_fit_command(o);
  ASSERT_TRUE(r.thermal.has_value());
  const double lo = r.thermal->model.thermal->lo_c, hi = r.thermal->model.thermal->hi_c;
  std::size_t outside = 0;
  for (double t : r.thermal->validation_temperature_c) outside += (t < lo || t > hi) ? 1u : 0u;
  ASSERT_GT(outside, 0u);
  EXPECT_EQ(r.report["thermal"]["validation_points_outside_range"].get<std::size_t>(), outside);
  std::size_t marked = 0;
  for (const auto& b : r.report["methods"]["zone_thermal"]["validation"]["by_temperature"]) {
    const double t = b["temperature_c"].get<double>();
    EXPECT_EQ(b["outside_calibrated_range"].get<bool>(), t < lo || t > hi) << t;
    marked += b["outside_calibrated_range"].get<bool>() ? 1u : 0u;
  }
  EXPECT_EQ(marked, 1u);
  EXPECT_NE(r.summary.find("outside the calibrated range"), std::string::npos) << r.summary;
}

TEST(ThermalFit, RegressionRecoversPolynomialsInTemperature) {
  std::srand(5);
  for (int order = 1; order <= 2; ++order) {
    for (int trial = 0; trial < 20; ++trial) {
      std::vector<double> d;
      std::vector<ThermalParams> p;
      ThermalParams a{}, b{}, c{};
      for (std::size_t k = 0; k < a.size(); ++k) {
        a[k] = std::rand() % 2001 - 1000.0;
        b[k] = (std::rand() % 2001 - 1000.0) * 1e-3;
        c[k] = order == 2 ? (std::rand() % 2001 - 1000.0) * 1e-5 : 0.0;
      }
      const int n = order + 1 + trial % 3;
      for (int i = 0; i < n; ++i) {
        const double di = -40.0 + 80.0 * i / (n - 1) + (std::rand() % 100) * 0.01;
        d.push_back(di);
        ThermalParams v{};
        for (std::size_t k = 0; k < v.size(); ++k) v[k] = a[k] + di * (b[k] + di * c[k]);
        p.push_back(v);
      }
      const ThermalRegression r = regress_thermal(d, p, order);
      EXPECT_EQ(r.has_standard_errors, n > order + 1);
      for (std::size_t k = 0; k < a.size(); ++k) {
        EXPECT_NEAR(r.value[k], a[k], 1e-8 * (1.0 + std::abs(a[k])));
        EXPECT_NEAR(r.d1[k], b[k], 1e-9 * (1.0 + std::abs(a[k])));
        EXPECT_NEAR(r.d2[k], c[k], 1e-10 * (1.0 + std::abs(a[k])));
      }
    }
  }
  EXPECT_THROW(regress_thermal({0.0, 1.0}, std::vector<ThermalParams>(2), 2), std::invalid_argument);
}

TEST(ThermalFit, CommandLineTakesSeveralCampaignsAndRefusesMixedOnes) {
  const auto& c = thermal_case();
  const auto& d = c.dir;
  const std::string campaigns = starcal::badinput::quote(d / "c0.csv") + " " + starcal::badinput::quote(d / "c1.csv") +
                                " " + starcal::badinput::quote(d / "c2.csv");
  TempDir out("thermal-cli");
  auto r = starcal::badinput::run_cli("fit " + campaigns + " --validation " + starcal::badinput::quote(d / "v.csv") +
                                          " --methods zone,polynomial --quiet --table " +
                                          starcal::badinput::quote(out / "t.bin") + " --report " +
                                          starcal::badinput::quote(out / "r.json"),
                                      out.path());
  ASSERT_EQ(r.status, 0) << r.all();
  EXPECT_EQ(read_bytes(out / "t.bin"), read_bytes(d / "t.bin"));
  const auto report = nlohmann::json::parse(read_text(out / "r.json"));
  EXPECT_EQ(report["thermal"]["plateaus"].size(), 3u);
  // A campaign without the column among ones with it: refused at its first row, nothing written.
  std::string plain = read_text(d / "c1.csv");
  plain = plain.substr(0, plain.find('\n') + 1) + "azimuth_deg,elevation_deg,x_px,y_px,t\n" +
          plain.substr(plain.find("temperature_c\n") + 14);
  write_text(out / "plain.csv", plain);
  r = starcal::badinput::run_cli("fit " + starcal::badinput::quote(d / "c0.csv") + " " +
                                     starcal::badinput::quote(out / "plain.csv") + " --validation " +
                                     starcal::badinput::quote(d / "v.csv") + " --quiet --table " +
                                     starcal::badinput::quote(out / "t2.bin") + " --report " +
                                     starcal::badinput::quote(out / "r2.json"),
                                 out.path());
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.errors.find("plain.csv:3: no temperature_c column, but"), std::string::npos) << r.all();
  EXPECT_FALSE(fs::exists(out / "t2.bin"));
  EXPECT_FALSE(fs::exists(out / "r2.json"));
}

}  // namespace
