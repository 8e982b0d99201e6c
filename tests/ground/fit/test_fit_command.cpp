// The fit command's output sets and its S-curve rule, through the real CLI:
// `demo` writes its whole output set or nothing, and a scan whose S-curve
// makes the temperature model's held-out figure worse is left out of the
// table as it is with one plateau.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "support/cli_contract.hpp"

namespace {

namespace fs = std::filesystem;
using starcal::badinput::quote;
using starcal::badinput::read_text;
using starcal::badinput::run_cli;
using starcal::badinput::TempDir;

/// Every entry under `dir` (relative path, and the bytes of each file).
std::vector<std::string> tree(const fs::path& dir) {
  std::vector<std::string> out;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    const std::string rel = fs::relative(e.path(), dir).string();
    if (rel.rfind(".run.", 0) == 0) continue;
    out.push_back(rel + (e.is_regular_file() ? "=" + read_text(e.path()) : "/"));
  }
  std::sort(out.begin(), out.end());
  return out;
}

TEST(DemoOutputs, AFailureInTheLastStepLeavesTheFolderAsItWas) {
  TempDir t("demo-late-failure");
  const fs::path out = t / "out";
  fs::create_directories(out / "orbit" / "table.bin");  // the recalibrated table's path is a folder
  starcal::badinput::write_text(out / "campaign.csv", "an earlier campaign\n");
  const auto before = tree(out);
  const auto r = run_cli("demo --out " + quote(out), t.path());
  EXPECT_NE(r.status, 0) << r.all();
  EXPECT_NE(r.errors.find("table.bin"), std::string::npos) << r.errors;
  EXPECT_EQ(tree(out), before) << "the demo wrote part of its output set";
}

/// One demo run shared by the tests below (its thermal campaigns and the physical sensor's scan).
class ThermalScan : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new TempDir("thermal-scan");
    const auto r = run_cli("demo --out " + quote(*dir_ / "demo"), dir_->path());
    ASSERT_EQ(r.status, 0) << r.all();
  }
  static void TearDownTestSuite() {
    delete dir_;
    dir_ = nullptr;
  }
  static std::string thermal_fit(const std::string& out, bool with_scan) {
    const fs::path d = dir_->path() / "demo";
    std::string args = "fit";
    for (const auto& e : fs::directory_iterator(d / "thermal")) {
      if (e.path().filename().string().rfind("campaign_", 0) == 0) args += " " + quote(e.path());
    }
    args += " --validation " + quote(d / "thermal" / "validation.csv") + " --methods polynomial,zone --quiet";
    if (with_scan) args += " --scurve-scan " + quote(d / "physical" / "scan.csv");
    return args + " --table " + quote(dir_->path() / (out + ".bin")) + " --report " +
           quote(dir_->path() / (out + ".json"));
  }
  static TempDir* dir_;
};
TempDir* ThermalScan::dir_ = nullptr;

TEST_F(ThermalScan, AScanFromAnotherSensorIsLeftOutOfTheTemperatureModel) {
  // The physical sensor's scan on the thermal sensor (no pixel-phase bias of
  // that shape): its S-curve makes the temperature model's validation figure
  // worse, so the table is the temperature model without it, byte for byte.
  const auto with = run_cli(thermal_fit("with", true), dir_->path());
  ASSERT_EQ(with.status, 0) << with.all();
  const auto plain = run_cli(thermal_fit("plain", false), dir_->path());
  ASSERT_EQ(plain.status, 0) << plain.all();
  EXPECT_NE(with.errors.find("does not lower the temperature model's held-out figure"), std::string::npos)
      << with.errors;
  EXPECT_EQ(read_text(dir_->path() / "with.bin"), read_text(dir_->path() / "plain.bin"))
      << "the table carries the rejected S-curve";
  const auto r = nlohmann::json::parse(read_text(dir_->path() / "with.json"));
  EXPECT_FALSE(r.contains("scurve"));
  EXPECT_FALSE(r["methods"].contains("zone_scurve"));
  ASSERT_TRUE(r.contains("scurve_rejected"));
  const auto& j = r["scurve_rejected"];
  EXPECT_GT(j["zone_thermal_scurve_x_3sigma_arcsec"].get<double>() + j["zone_thermal_scurve_y_3sigma_arcsec"].get<double>(),
            j["zone_thermal_x_3sigma_arcsec"].get<double>() + j["zone_thermal_y_3sigma_arcsec"].get<double>());
  const auto p = nlohmann::json::parse(read_text(dir_->path() / "plain.json"));
  EXPECT_EQ(j["zone_thermal_x_3sigma_arcsec"], p["methods"]["zone_thermal"]["validation"]["x_3sigma_arcsec"]);
  const std::string doc = read_text(fs::path(STARCAL_SOURCE_DIR) / "docs" / "conventions.md");
  for (auto it = j.begin(); it != j.end(); ++it) {
    const std::string k = "scurve_rejected." + it.key();
    EXPECT_NE(doc.find("`" + k + "`"), std::string::npos) << "docs/conventions.md lacks `" << k << "`";
  }
}

TEST_F(ThermalScan, EveryThreeSigmaOnScreenHasItsMax) {
  const auto r = run_cli(thermal_fit("screen", false), dir_->path());
  ASSERT_EQ(r.status, 0) << r.all();
  for (const auto& line : starcal::badinput::lines_of(r.output)) {
    if (line.find("degC: zone_thermal") == std::string::npos) continue;
    EXPECT_NE(line.find("zone_thermal"), std::string::npos);
    EXPECT_EQ(std::count(line.begin(), line.end(), '('), 3) << line;  // two "(max" and the unit
    EXPECT_NE(line.find("(max "), std::string::npos) << line;
  }
}

}  // namespace

// --- evaluate and diff ---------------------------------------------------------

#include <cstring>

#include <Eigen/Dense>

#include "starcal/common/byte_order.hpp"
#include "support/report_keys.hpp"
#include "support/table_seal.hpp"

namespace {

using starcal::badinput::read_bytes;
using starcal::badinput::write_bytes;

/// Every key of a report is in docs/conventions.md (a METHOD or a table_a/b
/// key by its documented spelling).
void expect_keys_documented(const nlohmann::json& report) {
  const std::string doc = read_text(fs::path(STARCAL_SOURCE_DIR) / "docs" / "conventions.md");
  std::vector<std::string> keys;
  starcal::test::key_paths(report, "", keys);
  for (std::string k : keys) {
    if (k.rfind("methods.METHOD.validation.", 0) == 0) k = "methods.METHOD.validation.*";
    if (k.rfind("table_a.", 0) == 0 || k.rfind("table_b.", 0) == 0) k = k.substr(0, 7) + ".*";
    EXPECT_NE(doc.find("`" + k + "`"), std::string::npos) << "docs/conventions.md lacks `" << k << "`";
  }
}

TEST_F(ThermalScan, EvaluateOnTheFitsOwnValidationFileGivesTheFitsFigures) {
  const fs::path d = dir_->path() / "demo";
  const std::pair<fs::path, std::string> sets[] = {{d, "zone"}, {d / "physical", "zone_scurve"}, {d / "thermal", "zone_thermal"}};
  for (const auto& [dir, method] : sets) {
    const fs::path out = dir_->path() / ("evaluate-" + method + ".json");
    const auto r = run_cli("evaluate --table " + quote(dir / "table.bin") + " " + quote(dir / "validation.csv") +
                               " --fit-report " + quote(dir / "report.json") + " --report " + quote(out),
                           dir_->path());
    ASSERT_EQ(r.status, 0) << r.all();
    EXPECT_NE(r.output.find("(max "), std::string::npos) << r.output;
    const auto fit = nlohmann::json::parse(read_text(dir / "report.json"));
    const auto ev = nlohmann::json::parse(read_text(out));
    EXPECT_EQ(ev["table"]["method"], method);
    EXPECT_EQ(ev["alignment"]["source"], "fit_report");
    EXPECT_EQ(ev["validation"]["points"], fit["validation"]["points"]);
    // The fit counts the points outside the paper fit's mesh before any S-curve; evaluate, the table's.
    if (method == "zone") EXPECT_EQ(ev["validation"]["extrapolated_points"], fit["validation"]["extrapolated_points"]);
    EXPECT_EQ(ev["validation"]["kind"], fit["validation"]["kind"]);
    const auto& want = fit["methods"][method]["validation"];
    const auto& got = ev["methods"][method]["validation"];
    ASSERT_TRUE(got.is_object()) << ev.dump(1);
    for (const char* k : {"x_3sigma_arcsec", "y_3sigma_arcsec", "x_max_arcsec", "y_max_arcsec", "x_mean_arcsec",
                          "y_mean_arcsec"}) {
      // The fitter's model and the runtime's double arithmetic round differently, nothing more
      // (the temperature model's optics, evaluated by the runtime from the stored block, to 1e-5 arcsec).
      EXPECT_NEAR(got[k].get<double>(), want[k].get<double>(), method == "zone_thermal" ? 2e-5 : 1e-9)
          << method << " " << k;
    }
    EXPECT_EQ(got["points"], want["points"]);
    expect_keys_documented(ev);
  }
}

TEST_F(ThermalScan, EvaluateWithoutAFitReportSolvesTheAlignmentAndSaysSo) {
  const fs::path d = dir_->path() / "demo";
  const fs::path out = dir_->path() / "evaluate-solved.json";
  const auto r = run_cli("evaluate --table " + quote(d / "table.bin") + " " + quote(d / "validation.csv") + " --report " +
                             quote(out) + " --plots " + quote(dir_->path() / "evaluate-plots"),
                         dir_->path());
  EXPECT_TRUE(fs::exists(dir_->path() / "evaluate-plots" / "evaluate-residuals.svg"));
  EXPECT_EQ(starcal::badinput::lines_of(read_text(dir_->path() / "evaluate-plots" / "evaluate-residuals.csv")).size(), 201u);
  ASSERT_EQ(r.status, 0) << r.all();
  EXPECT_NE(r.output.find("best rotation"), std::string::npos) << r.output;
  const auto ev = nlohmann::json::parse(read_text(out));
  const auto fit = nlohmann::json::parse(read_text(d / "report.json"));
  EXPECT_EQ(ev["alignment"]["source"], "best_rotation");
  EXPECT_TRUE(ev["alignment"]["note"].is_string());
  // The rotation fitted on the scored points can only lower the spread, and
  // the mean error it leaves is near zero.
  const auto& got = ev["methods"]["zone"]["validation"];
  const auto& fitted = fit["methods"]["zone"]["validation"];
  EXPECT_LE(got["x_3sigma_arcsec"].get<double>() + got["y_3sigma_arcsec"].get<double>(),
            fitted["x_3sigma_arcsec"].get<double>() + fitted["y_3sigma_arcsec"].get<double>() + 1e-9);
  EXPECT_LT(std::abs(got["x_mean_arcsec"].get<double>()), 0.5);
  EXPECT_LT(std::abs(got["y_mean_arcsec"].get<double>()), 0.5);
  expect_keys_documented(ev);
}

TEST_F(ThermalScan, EvaluateRefusesBadInputNamingFileAndLine) {
  const fs::path d = dir_->path() / "demo";
  TempDir t("evaluate-bad");
  std::vector<std::string> lines = starcal::badinput::lines_of(read_text(d / "validation.csv"));
  std::size_t data = 0;
  while (lines[data].empty() || lines[data][0] == '#') ++data;  // the header line
  const std::size_t bad = data + 2;  // the second data row
  lines[bad] = "12.5,abc,400,400";
  starcal::badinput::write_text(t / "v.csv", starcal::badinput::join_lines(lines));
  const auto r = run_cli("evaluate --table " + quote(d / "table.bin") + " " + quote(t / "v.csv") + " --report " +
                             quote(t / "r.json"),
                         t.path());
  starcal::badinput::expect_refused(r, t / "v.csv", static_cast<int>(bad + 1), {{"number", "numeric"}}, t.path(), {"v.csv"});
  // A fit report of another table: its alignment is not this table's.
  const auto other = run_cli("evaluate --table " + quote(d / "table.bin") + " " + quote(d / "validation.csv") +
                                 " --fit-report " + quote(d / "physical" / "report.json") + " --report " +
                                 quote(t / "r.json"),
                             t.path());
  starcal::badinput::expect_refused(other, d / "physical" / "report.json", 0, {{"not of the table"}}, t.path(), {"v.csv"});
}

/// A copy of `table` (f64) with the focal length times (1 + eps).
std::vector<std::uint8_t> with_focal_scaled(std::vector<std::uint8_t> t, double eps) {
  const std::size_t at = 32 + 8 * 21;  // scalar 21: f (docs/table-format.md)
  const double f = starcal::common::get_f64(t.data() + at);
  starcal::common::put_f64(t.data() + at, f * (1.0 + eps));
  EXPECT_TRUE(starcal::testing::reseal(t));
  return t;
}

TEST_F(ThermalScan, DiffOfATableWithItselfIsZero) {
  const fs::path d = dir_->path() / "demo";
  const fs::path out = dir_->path() / "diff-self.json";
  const auto r = run_cli("diff " + quote(d / "table.bin") + " " + quote(d / "table.bin") + " --report " + quote(out),
                         dir_->path());
  ASSERT_EQ(r.status, 0) << r.all();
  const auto j = nlohmann::json::parse(read_text(out));
  EXPECT_EQ(j["grid"]["points"], 64 * 64);
  EXPECT_LT(j["difference"]["total_max_arcsec"].get<double>(), 1e-6);
  EXPECT_LT(j["rotation"]["angle_arcsec"].get<double>(), 1e-6);
  expect_keys_documented(j);
}

TEST_F(ThermalScan, DiffOfAPerturbedFocalLengthGivesThePinholeFigure) {
  // Only f changes: the corrected centroids are the same in both tables, so
  // the expected figure follows from eq. 10 alone, computed here on the
  // runtime's corrected centroids (apply) with a separate Kabsch solution.
  const fs::path d = dir_->path() / "demo";
  TempDir t("diff-focal");
  const double eps = 2e-4;
  const auto base = read_bytes(d / "table.bin");
  write_bytes(t / "f.bin", with_focal_scaled(base, eps));
  const int n = 16;
  std::string grid = "x_px,y_px\n";
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < n; ++i) {
      grid += std::to_string((i + 0.5) * 1024.0 / n - 0.5) + "," + std::to_string((j + 0.5) * 1024.0 / n - 0.5) + "\n";
    }
  }
  starcal::badinput::write_text(t / "grid.csv", grid);
  ASSERT_EQ(run_cli("apply --table " + quote(d / "table.bin") + " " + quote(t / "grid.csv") + " --out " +
                        quote(t / "applied.csv"),
                    t.path())
                .status,
            0);
  const double f = starcal::common::get_f64(base.data() + 32 + 8 * 21);
  const double x0 = starcal::common::get_f64(base.data() + 32 + 8 * 22);
  const double y0 = starcal::common::get_f64(base.data() + 32 + 8 * 23);
  std::vector<Eigen::Vector3d> a, b;
  const auto rows = starcal::badinput::lines_of(read_text(t / "applied.csv"));
  for (std::size_t k = 1; k < rows.size(); ++k) {
    const auto c = starcal::badinput::split(rows[k]);
    if (c.size() < 4) continue;
    const double xc = std::stod(c[2]), yc = std::stod(c[3]);
    a.push_back(Eigen::Vector3d(-(xc - x0), -(yc - y0), f).normalized());
    b.push_back(Eigen::Vector3d(-(xc - x0), -(yc - y0), f * (1.0 + eps)).normalized());
  }
  ASSERT_EQ(a.size(), static_cast<std::size_t>(n * n));
  Eigen::Matrix3d h = Eigen::Matrix3d::Zero();
  for (std::size_t k = 0; k < a.size(); ++k) h += a[k] * b[k].transpose();
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(h, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d rot = svd.matrixU() * svd.matrixV().transpose();
  ASSERT_GT(rot.determinant(), 0.0);
  double max_x = 0.0, max_y = 0.0, max_total = 0.0;
  constexpr double kArcsec = 180.0 / 3.14159265358979323846 * 3600.0;
  for (std::size_t k = 0; k < a.size(); ++k) {
    const Eigen::Vector3d r = rot * b[k];
    max_x = std::max(max_x, std::abs((r.y() - a[k].y()) / a[k].z()) * kArcsec);
    max_y = std::max(max_y, std::abs((r.x() - a[k].x()) / a[k].z()) * kArcsec);
    max_total = std::max(max_total, std::atan2(a[k].cross(r).norm(), a[k].dot(r)) * kArcsec);
  }
  const auto r = run_cli("diff " + quote(d / "table.bin") + " " + quote(t / "f.bin") + " --grid 16 --report " +
                             quote(t / "diff.json") + " --plots " + quote(t / "plots"),
                         t.path());
  EXPECT_TRUE(fs::exists(t / "plots" / "diff.svg"));
  EXPECT_EQ(starcal::badinput::lines_of(read_text(t / "plots" / "diff.csv")).size(), static_cast<std::size_t>(n * n + 1));
  ASSERT_EQ(r.status, 0) << r.all();
  EXPECT_NE(r.output.find("(max "), std::string::npos) << r.output;
  const auto j = nlohmann::json::parse(read_text(t / "diff.json"));
  EXPECT_GT(max_total, 5.0);  // 200 ppm over a 10-degree half field: several arcsec at the corners
  EXPECT_NEAR(j["difference"]["x_max_arcsec"].get<double>(), max_x, 1e-6);
  EXPECT_NEAR(j["difference"]["y_max_arcsec"].get<double>(), max_y, 1e-6);
  EXPECT_NEAR(j["difference"]["total_max_arcsec"].get<double>(), max_total, 1e-6);
}

TEST_F(ThermalScan, DiffRefusesTablesOfDifferentDetectors) {
  const fs::path d = dir_->path() / "demo";
  TempDir t("diff-detector");
  // The same campaign fitted for a larger detector (its nodes lie on both).
  const auto fit = run_cli("fit " + quote(d / "campaign.csv") + " --validation " + quote(d / "validation.csv") +
                               " --methods polynomial,zone --quiet --detector-width 1280 --detector-height 1280 --table " +
                               quote(t / "wide.bin"),
                           t.path());
  ASSERT_EQ(fit.status, 0) << fit.all();
  const auto r = run_cli("diff " + quote(d / "table.bin") + " " + quote(t / "wide.bin") + " --report " +
                             quote(t / "r.json"),
                         t.path());
  starcal::badinput::expect_refused(r, t / "wide.bin", 0, {{"different detectors"}}, t.path(), {"wide.bin"});
}

}  // namespace
