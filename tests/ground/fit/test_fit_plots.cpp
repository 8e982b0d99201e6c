// The plots of `fit --plots`: the arrow scale follows the data, every vector
// plot has a scale arrow in its legend, every SVG has its CSV with a header
// documented in docs/conventions.md ("Plot data"), and the S-curve and
// temperature-law plots appear exactly when the fit has a scan or a
// temperature model.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <regex>
#include <set>
#include <string>
#include <vector>

#include "starcal/ground/fit/fit_plots.hpp"
#include "starcal/ground/io/csv_records.hpp"
#include "support/cli_contract.hpp"

namespace {

namespace g = starcal::ground;
using namespace starcal::badinput;

// A 5 x 5 mesh over a 1024 px detector (spacing 256 px) and errors of a
// given size at random points.
struct Field {
  g::CalibrationModel model;
  std::vector<g::EvalPoint> points;
  std::vector<Eigen::Vector2d> errors;
};

Field field(double error_rad) {
  Field f;
  f.model.intrinsics.f_px = 3000.0;
  auto& m = f.model.mesh;
  m.nx = m.ny = 5;
  for (int j = 0; j < 5; ++j) {
    for (int i = 0; i < 5; ++i) {
      m.node_x.push_back(i * 256.0);
      m.node_y.push_back(j * 256.0);
      m.node_synthesized.push_back(0);
    }
  }
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> pos(100.0, 900.0), e(-1.0, 1.0);
  for (int k = 0; k < 200; ++k) {
    f.points.push_back({0.0, 0.0, pos(rng), pos(rng)});
    f.errors.emplace_back(e(rng) * error_rad, e(rng) * error_rad);
  }
  return f;
}

g::ResidualPlotInput input(const Field& f) {
  g::ResidualPlotInput in;
  in.name = "r";
  in.title = "t";
  in.figures_note = "n";
  in.legend = "error";
  in.model = &f.model;
  in.points = f.points;
  in.errors_rad = f.errors;
  return in;
}

/// Drawn lengths (px) of the residual arrows' shafts, sorted.
std::vector<double> arrow_lengths(const std::string& svg) {
  static const std::regex line(
      "<line x1=\"([-0-9.]+)\" y1=\"([-0-9.]+)\" x2=\"([-0-9.]+)\" y2=\"([-0-9.]+)\" stroke=\"#1f5fbf\" stroke-width=\"1.00\"");
  std::vector<double> out;
  for (auto it = std::sregex_iterator(svg.begin(), svg.end(), line); it != std::sregex_iterator(); ++it) {
    const auto& m = *it;
    out.push_back(std::hypot(std::stod(m[3]) - std::stod(m[1]), std::stod(m[4]) - std::stod(m[2])));
  }
  std::sort(out.begin(), out.end());
  return out;
}

TEST(FitPlots, ArrowScaleFollowsTheDataAndPrintsIt) {
  const Field small = field(1e-6), large = field(1e-4);
  const double s_small = g::residual_arrow_scale(input(small)), s_large = g::residual_arrow_scale(input(large));
  EXPECT_NEAR(s_small / s_large, 100.0, 1e-9) << s_small << " " << s_large;
  g::PlotFiles a, b;
  g::add_residual_plot(a, input(small));
  g::add_residual_plot(b, input(large));
  const std::vector<double> la = arrow_lengths(a.at("r.svg")), lb = arrow_lengths(b.at("r.svg"));
  ASSERT_EQ(la.size(), 200u);
  ASSERT_EQ(la.size(), lb.size());
  for (std::size_t k = 0; k < la.size(); ++k) EXPECT_NEAR(la[k], lb[k], 0.03) << k;  // drawn to 0.01 px
  // The 95th-percentile arrow within half the mesh spacing (256 data px,
  // 670/1024 drawn px each), and no less than 1/2.5 of that (1-2-5 steps).
  const double spacing_drawn = 256.0 * 670.0 / 1024.0;
  const double p95 = la[static_cast<std::size_t>(0.95 * 200) - 1];
  EXPECT_LE(p95, g::kArrowSpacingFraction * spacing_drawn * 1.001);
  EXPECT_GE(p95, g::kArrowSpacingFraction * spacing_drawn / 2.5 * 0.999);
  // The scale is printed.
  char scale[32];
  std::snprintf(scale, sizeof scale, "x %g", s_small);
  EXPECT_NE(a.at("r.svg").find(scale), std::string::npos) << scale;
}

TEST(FitPlots, LegendHasAScaleArrowInArcsec) {
  const Field small = field(1e-6), large = field(1e-4);
  g::PlotFiles a, b;
  g::add_residual_plot(a, input(small));
  g::add_residual_plot(b, input(large));
  static const std::regex arrow("<g class=\"legend-arrow\" data-length-px=\"([0-9.]+)\">.*?font-size=\"10\">([0-9.e+-]+) arcsec");
  std::smatch ma, mb;
  ASSERT_TRUE(std::regex_search(a.at("r.svg"), ma, arrow)) << a.at("r.svg").substr(a.at("r.svg").size() - 800);
  ASSERT_TRUE(std::regex_search(b.at("r.svg"), mb, arrow));
  EXPECT_GT(std::stod(ma[1]), 3.0) << "a visible arrow";
  EXPECT_NEAR(std::stod(ma[1]), std::stod(mb[1]), 0.02) << "the same drawn length";
  EXPECT_NEAR(std::stod(mb[2]) / std::stod(ma[2]), 100.0, 1e-6) << "for lengths 100 x apart";
}

TEST(FitPlots, TemperatureTagsNameFiles) {
  EXPECT_EQ(g::temperature_tag(20.004), "20");
  EXPECT_EQ(g::temperature_tag(-10.2), "minus10");
  EXPECT_EQ(g::temperature_tag(-0.02), "0");
  EXPECT_EQ(g::temperature_tag(22.46, 1), "22.5");
}

/// The CSV headers docs/conventions.md documents under "### Plot data".
std::set<std::string> documented_headers() {
  const std::string doc = read_text(fs::path(STARCAL_SOURCE_DIR) / "docs" / "conventions.md");
  const std::size_t a = doc.find("### Plot data");
  const std::size_t b = doc.find("\n### ", a + 1);
  std::set<std::string> out;
  if (a == std::string::npos) return out;
  // Backticked text may wrap across lines in the source.
  std::string section = doc.substr(a, b == std::string::npos ? std::string::npos : b - a);
  std::replace(section.begin(), section.end(), '\n', ' ');
  static const std::regex code("`([a-z0-9_,]+)`");
  for (auto it = std::sregex_iterator(section.begin(), section.end(), code); it != std::sregex_iterator(); ++it) {
    const std::string s = (*it)[1];
    if (s.find(',') != std::string::npos) out.insert(s);
  }
  return out;
}

struct Mode {
  std::vector<std::string> files;  ///< of the plot folder
  std::string why;                 ///< non-empty: the run failed
};

/// Simulates and fits one kind of campaign, the plots into DIR/plots.
Mode run_mode(const TempDir& d, const std::string& simulate, const std::string& fit_inputs) {
  Mode m;
  const RunResult sim = run_cli("simulate --out " + quote(d / "sim") + " " + simulate, d.path());
  if (sim.status != 0) {
    m.why = sim.all();
    return m;
  }
  const RunResult fit = run_cli("fit " + fit_inputs + " --table " + quote(d / "t.bin") + " --report " + quote(d / "r.json") +
                                    " --plots " + quote(d / "plots") + " --methods zone,polynomial --quiet",
                                d.path());
  if (fit.status != 0) {
    m.why = fit.all();
    return m;
  }
  m.files = entries(d / "plots");
  std::sort(m.files.begin(), m.files.end());
  return m;
}

void expect_every_svg_has_its_documented_csv(const TempDir& d, const Mode& m) {
  const std::set<std::string> headers = documented_headers();
  ASSERT_GE(headers.size(), 5u) << "docs/conventions.md lists the plot CSVs' headers under ### Plot data";
  std::size_t svgs = 0;
  for (const auto& name : m.files) {
    if (fs::path(name).extension() != ".svg") continue;
    ++svgs;
    const fs::path csv = d / "plots" / (fs::path(name).stem().string() + ".csv");
    ASSERT_TRUE(fs::exists(csv)) << csv;
    const std::string text = read_text(csv);
    const std::string header = text.substr(0, text.find('\n'));
    EXPECT_TRUE(headers.count(header) == 1) << csv << ": header " << header << " is not documented";
    const auto rec = g::read_csv_records(csv);
    EXPECT_FALSE(rec.rows.empty()) << csv;
  }
  EXPECT_EQ(2 * svgs, m.files.size()) << "an SVG and a CSV each, nothing else";
}

std::size_t count_prefix(const std::vector<std::string>& files, const std::string& prefix, const std::string& ext) {
  return static_cast<std::size_t>(std::count_if(files.begin(), files.end(), [&](const std::string& f) {
    return f.rfind(prefix, 0) == 0 && fs::path(f).extension() == ext;
  }));
}

TEST(FitPlots, PlainFitHasNeitherScurveNorTemperaturePlots) {
  TempDir d("plots-plain");
  const Mode m = run_mode(d, "--lattice 6 --frames 3 --validation-points 20 --seed 3",
                          quote(d / "sim" / "campaign.csv") + " --validation " + quote(d / "sim" / "validation.csv"));
  ASSERT_TRUE(m.why.empty()) << m.why;
  expect_every_svg_has_its_documented_csv(d, m);
  EXPECT_EQ(count_prefix(m.files, "scurve-site-", ".svg"), 0u);
  EXPECT_EQ(count_prefix(m.files, "thermal-", ".svg"), 0u);
  EXPECT_EQ(count_prefix(m.files, "zone_scurve-residuals", ".svg"), 0u);
  EXPECT_EQ(count_prefix(m.files, "zone_thermal-residuals", ".svg"), 0u);
  EXPECT_EQ(count_prefix(m.files, "zone-residuals", ".svg"), 1u);
}

TEST(FitPlots, ScanGivesTheScurvePerSiteAndTheTablesResidualsAfterIt) {
  TempDir d("plots-scan");
  const Mode m = run_mode(d, "--lattice 6 --frames 3 --validation-points 20 --seed 3 --scan",
                          quote(d / "sim" / "campaign.csv") + " --validation " + quote(d / "sim" / "validation.csv") +
                              " --scurve-scan " + quote(d / "sim" / "scan.csv"));
  ASSERT_TRUE(m.why.empty()) << m.why;
  expect_every_svg_has_its_documented_csv(d, m);
  const auto report = nlohmann::json::parse(read_text(d / "r.json"));
  ASSERT_TRUE(report.contains("scurve")) << "the S-curve went into the table";
  EXPECT_EQ(count_prefix(m.files, "scurve-site-", ".svg"), report.at("scurve").at("sites").size());
  EXPECT_EQ(count_prefix(m.files, "zone_scurve-residuals", ".svg"), 1u);
  EXPECT_EQ(count_prefix(m.files, "thermal-", ".svg"), 0u);
  // The measured bias scatters about the fitted curve by the site's residual.
  const auto rec = g::read_csv_records(d / "plots" / "scurve-site-1.csv");
  ASSERT_GE(rec.rows.size(), 36u);
}

TEST(FitPlots, TemperatureModelGivesTheLawOfEveryParameterAndResidualsPerPlateau) {
  TempDir d("plots-thermal");
  const Mode m = run_mode(d, "--preset thermal --lattice 6 --frames 3 --validation-points 12 --seed 3",
                          quote(d / "sim" / "campaign_m20c.csv") + " " + quote(d / "sim" / "campaign_p20c.csv") + " " +
                              quote(d / "sim" / "campaign_p60c.csv") + " --validation " + quote(d / "sim" / "validation.csv"));
  ASSERT_TRUE(m.why.empty()) << m.why;
  expect_every_svg_has_its_documented_csv(d, m);
  EXPECT_EQ(count_prefix(m.files, "thermal-", ".svg"), 21u) << "f, x0, y0, rx0..rx8, ry0..ry8";
  for (const char* t : {"0", "20", "40"}) {
    EXPECT_TRUE(std::find(m.files.begin(), m.files.end(), "zone_thermal-residuals-" + std::string(t) + "C.svg") != m.files.end())
        << t;
  }
  EXPECT_EQ(count_prefix(m.files, "zone_thermal-residuals-", ".svg"), 3u);
  EXPECT_EQ(count_prefix(m.files, "scurve-site-", ".svg"), 0u);
  const auto rec = g::read_csv_records(d / "plots" / "thermal-f_px.csv");
  EXPECT_EQ(rec.rows.size(), 3u) << "one row per plateau";
}

}  // namespace

namespace {

TEST(FitPlots, TemperatureModelWithAScanHasBothAndTheTablesResidualsPerPlateauOnly) {
  TempDir d("plots-thermal-scan");
  const Mode m = run_mode(d, "--preset thermal --lattice 6 --frames 3 --validation-points 12 --seed 3 --scan",
                          quote(d / "sim" / "campaign_m20c.csv") + " " + quote(d / "sim" / "campaign_p20c.csv") + " " +
                              quote(d / "sim" / "campaign_p60c.csv") + " --validation " + quote(d / "sim" / "validation.csv") +
                              " --scurve-scan " + quote(d / "sim" / "scan.csv"));
  ASSERT_TRUE(m.why.empty()) << m.why;
  expect_every_svg_has_its_documented_csv(d, m);
  const auto report = nlohmann::json::parse(read_text(d / "r.json"));
  ASSERT_TRUE(report.contains("scurve"));
  EXPECT_EQ(count_prefix(m.files, "scurve-site-", ".svg"), report.at("scurve").at("sites").size());
  EXPECT_EQ(count_prefix(m.files, "thermal-", ".svg"), 21u);
  EXPECT_EQ(count_prefix(m.files, "zone_thermal-residuals-", ".svg"), 3u);
  EXPECT_EQ(count_prefix(m.files, "zone_scurve-residuals", ".svg"), 0u) << "the table is the temperature model's";
}

}  // namespace
