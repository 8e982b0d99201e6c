// The sky test end to end on the paper's sensor (the paper's §2.2, Table 2): the
// calibration campaign is simulated and fitted in-process, the table models
// fly through the flight runtime, and the low-frequency attitude errors are
// compared with the calibration estimate.
#include "starcal/ground/sky/sky_pipeline.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace sg = starcal::ground;

namespace {

const sg::SkyPipelineResult& paper_run() {
  static const sg::SkyPipelineResult r = [] {
    sg::SkyPipelineOptions o;  // the defaults of `starcal sky`: 12 000 frames at 0.33 s, 18 stars
    return sg::run_sky_pipeline(o);
  }();
  return r;
}

}  // namespace

TEST(SkyPipeline, ZoneDivisionGivesTheSmallestLowFrequencyError) {
  const auto& r = paper_run();
  ASSERT_EQ(r.methods.size(), 4u);
  const auto* zone = r.method("zone");
  ASSERT_NE(zone, nullptr);
  for (const auto& m : r.methods) {
    if (m.name == "zone") continue;
    EXPECT_LT(zone->simulated_lsfe_x_arcsec, m.simulated_lsfe_x_arcsec) << m.name;
    EXPECT_LT(zone->simulated_lsfe_y_arcsec, m.simulated_lsfe_y_arcsec) << m.name;
  }
  EXPECT_NE(zone->applied_by.find("flight runtime"), std::string::npos);
  EXPECT_NE(r.method("polynomial")->applied_by.find("flight runtime"), std::string::npos);
}

TEST(SkyPipeline, SimulatedOverEstimatedLiesBetweenHalfAnd1Point3) {
  const auto& r = paper_run();
  EXPECT_NEAR(r.sky.mean_stars_per_frame, 18.0, 3.0);
  EXPECT_EQ(r.sky.frames_skipped, 0);
  for (const auto& m : r.methods) {
    EXPECT_GE(m.ratio_x, 0.5) << m.name;
    EXPECT_LE(m.ratio_x, 1.3) << m.name;
    EXPECT_GE(m.ratio_y, 0.5) << m.name;
    EXPECT_LE(m.ratio_y, 1.3) << m.name;
    EXPECT_EQ(m.stars_dropped, 0) << m.name;
  }
}

TEST(SkyPipeline, ReportAndPlots) {
  const auto& r = paper_run();
  const auto j = sg::sky_report_json(r);
  for (const char* name : {"radial", "polynomial", "zone", "neural_net"})
    for (const char* key : {"estimated_lsfe_x_arcsec", "estimated_lsfe_y_arcsec", "simulated_lsfe_x_arcsec",
                            "simulated_lsfe_y_arcsec"}) {
      ASSERT_TRUE(j["methods"][name].contains(key)) << name << "." << key;
      EXPECT_GT(j["methods"][name][key].get<double>(), 0.0) << name << "." << key;
    }
  EXPECT_EQ(j["sky_test"]["frames"].get<int>(), 12000);
  const auto plots = sg::sky_plots(r);
  for (const char* f : {"sky-trails.svg", "sky-attitude-x.svg", "sky-attitude-y.svg", "sky-trends-x.svg",
                        "sky-trends-y.svg"}) {
    ASSERT_TRUE(plots.count(f)) << f;
    EXPECT_NE(plots.at(f).find("<svg"), std::string::npos);
    EXPECT_NE(plots.at(f).find("</svg>"), std::string::npos);
    std::string csv = f;
    csv.replace(csv.size() - 4, 4, ".csv");  // each plot's data beside it
    ASSERT_TRUE(plots.count(csv)) << csv;
    EXPECT_GT(std::count(plots.at(csv).begin(), plots.at(csv).end(), '\n'), 10) << csv;
  }
  EXPECT_NE(plots.at("sky-attitude-x.svg").find("arcsec"), std::string::npos);
  EXPECT_NE(plots.at("sky-trails.svg").find("x (px)"), std::string::npos);
}

TEST(SkyPipeline, FixedPointTablesGiveTheSameFigures) {
  sg::SkyPipelineOptions o;
  o.sky.frames = 3000;
  const auto a = sg::run_sky_pipeline(o);
  o.scalar = starcal::common::ScalarKind::kFixed;
  const auto b = sg::run_sky_pipeline(o);
  for (const char* name : {"polynomial", "zone"}) {
    EXPECT_NEAR(a.method(name)->simulated_lsfe_x_arcsec, b.method(name)->simulated_lsfe_x_arcsec, 0.02) << name;
    EXPECT_NEAR(a.method(name)->simulated_lsfe_y_arcsec, b.method(name)->simulated_lsfe_y_arcsec, 0.02) << name;
  }
}

TEST(SkyCli, WritesReportAndPlotsAndRejectsBadOptions) {
  const auto dir = std::filesystem::temp_directory_path() / "starcal_sky_cli_test";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const std::string report = (dir / "sky.json").string();
  const std::string cmd = std::string(STARCAL_CLI) + " sky --frames 1500 --report " + report + " --plots " +
                          (dir / "plots").string() + " > " + (dir / "out.txt").string() + " 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  std::ifstream in(report);
  std::stringstream ss;
  ss << in.rdbuf();
  const auto j = nlohmann::json::parse(ss.str());
  EXPECT_TRUE(j["methods"]["zone"].contains("simulated_lsfe_x_arcsec"));
  EXPECT_TRUE(std::filesystem::exists(dir / "plots" / "sky-trails.svg"));
  const std::string bad_report = (dir / "bad.json").string();
  const std::string bad = std::string(STARCAL_CLI) + " sky --frames 1 --report " + bad_report + " > /dev/null 2>&1";
  EXPECT_NE(std::system(bad.c_str()), 0);
  EXPECT_FALSE(std::filesystem::exists(bad_report));
  std::filesystem::remove_all(dir);
}
