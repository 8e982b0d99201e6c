// The report's geometry is the written table's: the turntable directions of
// the validation points rotated by the report's alignment_rad agree with the
// star vectors `apply` computes from the table, to the figure the report
// gives for the table, in every mode (one campaign; with a sub-pixel scan;
// a temperature model from several plateaus; both). The OpenCV camera file
// (--export-opencv) is fitted under the same alignment.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "starcal/ground/core/geometry.hpp"
#include "starcal/ground/fit/evaluation.hpp"
#include "starcal/ground/models/opencv_camera.hpp"
#include "support/cli_contract.hpp"

namespace {

namespace fs = std::filesystem;
namespace sg = starcal::ground;
using starcal::badinput::quote;
using starcal::badinput::read_text;
using starcal::badinput::run_cli;
using starcal::badinput::TempDir;

struct Row {
  double azimuth_deg = 0.0, elevation_deg = 0.0, x_px = 0.0, y_px = 0.0;
  Eigen::Vector3d v = Eigen::Vector3d::Zero();
};

/// The rows of `apply`'s output (every input column, then the vector).
std::vector<Row> read_applied(const fs::path& csv) {
  std::vector<Row> rows;
  std::map<std::string, std::size_t> col;
  for (const auto& line : starcal::badinput::lines_of(read_text(csv))) {
    if (line.empty() || line[0] == '#') continue;
    const auto cells = starcal::badinput::split(line);
    if (col.empty()) {
      for (std::size_t k = 0; k < cells.size(); ++k) col[cells[k]] = k;
      continue;
    }
    const auto at = [&](const char* name) { return std::stod(cells.at(col.at(name))); };
    Row r{at("azimuth_deg"), at("elevation_deg"), at("x_px"), at("y_px"), {at("vx"), at("vy"), at("vz")}};
    rows.push_back(r);
  }
  return rows;
}

sg::Alignment alignment_of(const nlohmann::json& report) {
  const auto& a = report.at("alignment_rad");
  return {a.at("phi1").get<double>(), a.at("phi2").get<double>(), a.at("phi3").get<double>()};
}

Eigen::Vector3d aligned_direction(const sg::Alignment& al, const Row& r) {
  return sg::alignment_matrix(al) * sg::turntable_direction(r.azimuth_deg * sg::kDegToRad, r.elevation_deg * sg::kDegToRad);
}

/// `figure` (the report's) and `measured` agree: 3 sigma within 5 % (+0.05"),
/// means within 0.05" plus 5 % of the 3 sigma.
void expect_same_figure(const nlohmann::json& figure, const sg::AxisFigures& measured, const std::string& what) {
  const double x = figure.at("x_3sigma_arcsec").get<double>(), y = figure.at("y_3sigma_arcsec").get<double>();
  EXPECT_NEAR(measured.x_3sigma_arcsec, x, 0.05 * x + 0.05) << what;
  EXPECT_NEAR(measured.y_3sigma_arcsec, y, 0.05 * y + 0.05) << what;
  EXPECT_NEAR(measured.x_mean_arcsec, figure.at("x_mean_arcsec").get<double>(), 0.05 + 0.05 * x) << what;
  EXPECT_NEAR(measured.y_mean_arcsec, figure.at("y_mean_arcsec").get<double>(), 0.05 + 0.05 * y) << what;
}

struct Mode {
  std::string name;
  bool thermal = false;
  bool scan = false;
  std::string table_method;
};

class ReportGeometry : public ::testing::TestWithParam<Mode> {};

TEST_P(ReportGeometry, AlignmentOfTheReportGivesTheTablesVectors) {
  const Mode& m = GetParam();
  TempDir dir("report-geometry-" + m.name);
  const fs::path sim = dir / "sim";
  // Small campaigns: a 6 x 6 lattice, 4 frames per node, a short scan.
  const auto s = run_cli("simulate --preset " + std::string(m.thermal ? "thermal" : "physical") + " --out " + quote(sim) +
                             " --lattice 6 --frames 4 --validation-points 60 --scan --scan-frames 4",
                         dir.path());
  ASSERT_EQ(s.status, 0) << s.all();
  std::string campaigns;
  if (m.thermal) {
    for (const char* c : {"campaign_m20c.csv", "campaign_p20c.csv", "campaign_p60c.csv"}) campaigns += quote(sim / c) + " ";
  } else {
    campaigns = quote(sim / "campaign.csv") + " ";
  }
  const fs::path report_path = dir / "r.json", table = dir / "t.bin", camera = dir / "camera.yml";
  const auto f = run_cli("fit " + campaigns + "--validation " + quote(sim / "validation.csv") + " --table " + quote(table) +
                             " --report " + quote(report_path) + " --methods polynomial,zone --quiet --export-opencv " +
                             quote(camera) + (m.scan ? " --scurve-scan " + quote(sim / "scan.csv") : std::string()),
                         dir.path());
  ASSERT_EQ(f.status, 0) << f.all();
  const auto a = run_cli("apply --table " + quote(table) + " " + quote(sim / "validation.csv") + " --out " +
                             quote(dir / "applied.csv"),
                         dir.path());
  ASSERT_EQ(a.status, 0) << a.all();
  const nlohmann::json report = nlohmann::json::parse(read_text(report_path));
  EXPECT_EQ(report["table"]["method"], m.table_method);
  const sg::Alignment al = alignment_of(report);
  const std::vector<Row> rows = read_applied(dir / "applied.csv");
  ASSERT_EQ(rows.size(), report.at("validation").at("points").get<std::size_t>());
  std::vector<Eigen::Vector2d> e;
  for (const auto& r : rows) e.push_back(sg::angle_error(aligned_direction(al, r), r.v));
  expect_same_figure(report.at("methods").at(m.table_method).at("validation"), sg::three_sigma(e),
                     m.name + ": apply's vectors against alignment_rad");
  // The OpenCV camera of the report (the file's numbers, the chosen model)
  // under the same alignment gives its methods.opencvN.
  const auto& cv = report.at("opencv_camera");
  sg::OpenCvCamera c;
  c.coefficients = cv.at("coefficients").get<int>();
  c.fx = cv.at("fx_px").get<double>();
  c.fy = cv.at("fy_px").get<double>();
  c.cx = cv.at("cx_px").get<double>();
  c.cy = cv.at("cy_px").get<double>();
  const auto dist = cv.at("distortion").get<std::vector<double>>();
  for (std::size_t k = 0; k < dist.size() && k < c.dist.size(); ++k) c.dist[k] = dist[k];
  // A 14-coefficient fit to 36 nodes is degenerate: said in report and summary.
  EXPECT_EQ(cv.at("degenerate").get<bool>(), cv.at("max_abs_coefficient").get<double>() > 100.0);
  EXPECT_EQ(f.output.find("OpenCV camera is degenerate") != std::string::npos, cv.at("degenerate").get<bool>());
  if (m.name == "scan" && c.coefficients == 14) EXPECT_TRUE(cv.at("degenerate").get<bool>());
  EXPECT_EQ(cv.at("method"), "opencv" + std::to_string(c.coefficients));
  std::vector<Eigen::Vector2d> ecv;
  for (const auto& r : rows) {
    const Eigen::Vector2d n = sg::opencv_undistort(c, r.x_px, r.y_px);
    ecv.push_back(sg::angle_error(aligned_direction(al, r), Eigen::Vector3d(-n.x(), -n.y(), 1.0).normalized()));
  }
  expect_same_figure(report.at("methods").at(cv.at("method").get<std::string>()).at("validation"), sg::three_sigma(ecv),
                     m.name + ": the OpenCV camera against alignment_rad");
  // The thermal figures span 0..40 degC, which the camera file cannot follow;
  // at one temperature it is close to the table's.
  if (!m.thermal) {
    EXPECT_LT(sg::three_sigma(ecv).x_3sigma_arcsec,
              3.0 * report["methods"][m.table_method]["validation"]["x_3sigma_arcsec"].get<double>() + 2.0);
  }
  // The attitude estimate (report and summary) is the written table's.
  const auto& att = report.at("attitude_estimate");
  EXPECT_EQ(att.at("method"), m.table_method);
  const double table_x = report["methods"][m.table_method]["validation"]["x_3sigma_arcsec"].get<double>();
  EXPECT_NEAR(att.at("x_3sigma_arcsec").get<double>(), table_x / std::sqrt(18.0), 1e-9);
  char line[64];
  std::snprintf(line, sizeof line, "%.2f / ", table_x / std::sqrt(18.0));
  const std::size_t at = f.output.find("attitude estimate (N = 18");
  ASSERT_NE(at, std::string::npos) << f.output;
  EXPECT_NE(f.output.find(line, at), std::string::npos) << f.output;
  // With a correction the paper's own core fit stays in the report, named.
  EXPECT_EQ(report.contains("pre_correction_fit"), m.scan || m.thermal);
}

INSTANTIATE_TEST_SUITE_P(EveryMode, ReportGeometry,
                         ::testing::Values(Mode{"plain", false, false, "zone"}, Mode{"scan", false, true, "zone_scurve"},
                                           Mode{"thermal", true, false, "zone_thermal"},
                                           Mode{"thermal_scan", true, true, "zone_thermal"}),
                         [](const ::testing::TestParamInfo<Mode>& i) { return i.param.name; });

}  // namespace
