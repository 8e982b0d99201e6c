// Per-star weights end to end: the σ fitted on the ground against the truth
// of a simulated sensor with field-dependent noise (fresh single-frame stars
// the fit never saw), `fit --star-sigma` and `apply`'s sigma columns through
// the real CLI, and the sky test's weighted attitude against the unweighted
// one on that sensor.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "starcal/flight/runtime.hpp"
#include "starcal/ground/core/geometry.hpp"
#include "starcal/ground/fit/evaluation.hpp"
#include "starcal/ground/fit/star_sigma.hpp"
#include "starcal/ground/sky/sky_pipeline.hpp"
#include "starcal/ground/sky/sky_weights.hpp"
#include "starcal/ground/table/table_writer.hpp"
#include "support/cli_contract.hpp"
#include "support/paper_fixture.hpp"

namespace sg = starcal::ground;
namespace sf = starcal::flight;
namespace sc = starcal::common;
namespace bi = starcal::badinput;
namespace fs = std::filesystem;

namespace {

struct Sample {
  double predicted_sq[2];  ///< σx², σy² the table returns for the star (arcsec²)
  double actual_sq[2];     ///< the star's squared direction error (arcsec²)
};

/// Fresh single-frame stars of the simulated sensor (centroid from the true
/// optics plus the sensor's noise at that place), corrected by the table
/// with its star weights: what each star is really wrong by, and what σ
/// the runtime returned for it.
std::vector<Sample> fresh_stars(const starcal::test::PaperCase& c, const std::vector<std::uint8_t>& table, int n) {
  auto t = std::make_unique<sf::CoefficientTable<double, 32, 32>>();
  EXPECT_EQ(sf::decode_table(table.data(), table.size(), *t), sc::TableStatus::kOk);
  const sg::SensorModel& s = c.sim.sensor;
  const double h = c.sim.config.half_field_deg;
  const Eigen::Matrix3d a = sg::alignment_matrix(s.alignment);
  std::mt19937_64 rng(99);
  std::uniform_real_distribution<double> u(-h, h);
  std::normal_distribution<double> g(0.0, 1.0);
  std::vector<Sample> out;
  for (int k = 0; k < n; ++k) {
    const double az = u(rng), el = u(rng);
    const Eigen::Vector3d w = a * sg::turntable_direction(az * sg::kDegToRad, el * sg::kDegToRad);
    Eigen::Vector2d p = sg::project(s, w, true);
    const double noise = sg::centroid_noise_px(s, p);
    p += noise * Eigen::Vector2d(g(rng), g(rng));
    const auto r = sf::correct_star_weighted(*t, p.x(), p.y());
    if (r.star.status != 0u || !r.has_sigma) continue;
    const Eigen::Vector3d lc(r.star.v.x, r.star.v.y, r.star.v.z);
    const Eigen::Vector2d e =
        sg::angle_error(sg::reference_vector(c.fit.model.alignment, az, el), lc) * sg::kArcsecPerRad;
    out.push_back({{r.sigma_x * r.sigma_x, r.sigma_y * r.sigma_y}, {e.x() * e.x(), e.y() * e.y()}});
  }
  return out;
}

}  // namespace

TEST(StarSigmaFit, MatchesTheTruthOfFreshStarsAcrossTheField) {
  const auto& c = []() -> const starcal::test::PaperCase& {
    static const starcal::test::PaperCase k = starcal::test::make_case("field_noise");
    return k;
  }();
  std::vector<sg::TurntablePoint> val;
  for (const auto& r : c.sim.validation) val.push_back({r.azimuth_deg, r.elevation_deg, r.x_px, r.y_px, 1, 0});
  std::vector<std::uint8_t> table = sg::pack_table(c.fit.model, sc::ScalarKind::kF64);
  const sg::StarSigmaEstimate e = sg::estimate_star_sigma(c.fit.model, table, c.fit.campaign, c.sim.campaign, val, "v");
  EXPECT_EQ(e.validation_points, val.size());
  EXPECT_GT(e.frame_samples, 1000u);
  sg::append_star_sigma(table, e, "t.bin");
  std::vector<Sample> s = fresh_stars(c, table, 20000);
  ASSERT_GT(s.size(), 15000u);
  // The stars the table calls good and those it calls poor (below and above
  // the median predicted σ), each against what they really were.
  for (int axis = 0; axis < 2; ++axis) {
    std::sort(s.begin(), s.end(), [axis](const Sample& a, const Sample& b) { return a.predicted_sq[axis] < b.predicted_sq[axis]; });
    double pred[2] = {0, 0}, act[2] = {0, 0};
    const std::size_t half = s.size() / 2;
    for (std::size_t k = 0; k < s.size(); ++k) {
      pred[k < half ? 0 : 1] += s[k].predicted_sq[axis];
      act[k < half ? 0 : 1] += s[k].actual_sq[axis];
    }
    for (int part = 0; part < 2; ++part) {
      const double ratio = std::sqrt(act[part] / pred[part]);  // actual RMS / predicted RMS
      std::printf("axis %d, %s half: actual RMS / predicted σ = %.3f\n", axis, part == 0 ? "good" : "poor", ratio);
      EXPECT_GT(ratio, 0.8) << "axis " << axis << " part " << part;
      EXPECT_LT(ratio, 1.25) << "axis " << axis << " part " << part;
    }
    // The field dependence is real and found: the poor half is much worse.
    EXPECT_GT(act[1] / act[0], 2.0) << "axis " << axis;
    EXPECT_GT(pred[1] / pred[0], 2.0) << "axis " << axis;
  }
}

TEST(StarSigmaFit, WeightedAttitudeIsNotWorseOnFieldDependentNoise) {
  sg::SkyPipelineOptions o;
  o.preset = "field_noise";
  o.sky.frames = 2000;
  o.sky.magnitude_noise = false;  // the noise the table can know: where the star is
  const sg::SkyPipelineResult r = sg::run_sky_pipeline(o);
  const sg::SkyWeightsResult w = sg::run_sky_weights(r);
  const auto& u = w.unweighted();
  const auto& v = w.weighted();
  std::printf("attitude 3σ x/y: unweighted %.3f/%.3f, weighted %.3f/%.3f arcsec\n", u.total_x_3sigma_arcsec,
              u.total_y_3sigma_arcsec, v.total_x_3sigma_arcsec, v.total_y_3sigma_arcsec);
  EXPECT_GT(w.sky.frames_solved, 1900);
  EXPECT_LE(v.total_x_3sigma_arcsec, u.total_x_3sigma_arcsec);
  EXPECT_LE(v.total_y_3sigma_arcsec, u.total_y_3sigma_arcsec);
  // Same frames, same stars: the unweighted run is the zone table's own.
  EXPECT_EQ(u.err_x_arcsec.size(), v.err_x_arcsec.size());
  const nlohmann::json j = sg::sky_weights_json(w);
  for (const char* k : {"unweighted", "weighted"}) {
    EXPECT_TRUE(j[k].contains("total_x_3sigma_arcsec")) << k;
    EXPECT_TRUE(j[k].contains("lsfe_y_arcsec")) << k;
  }
  EXPECT_TRUE(j.contains("ratio_total_x"));
}

TEST(StarSigmaFit, FitWritesTheBlockAndApplyTheColumns) {
  bi::TempDir d("star-sigma");
  const fs::path dir = d.path();
  ASSERT_EQ(bi::run_cli("simulate --out " + bi::quote(dir / "sim") + " --lattice 6 --frames 4 --validation-points 40 --seed 7", dir).status, 0);
  const fs::path campaign = dir / "sim" / "campaign.csv", validation = dir / "sim" / "validation.csv";
  // Without a validation set there is nothing held out: refused, nothing written.
  const auto no_val = bi::run_cli("fit " + bi::quote(campaign) + " --star-sigma --table " + bi::quote(dir / "x.bin"), dir);
  EXPECT_NE(no_val.status, 0);
  EXPECT_NE(no_val.errors.find("--star-sigma needs --validation"), std::string::npos) << no_val.all();
  EXPECT_FALSE(fs::exists(dir / "x.bin"));
  const auto fit = bi::run_cli("fit " + bi::quote(campaign) + " --validation " + bi::quote(validation) +
                                   " --star-sigma --table " + bi::quote(dir / "w.bin") + " --report " + bi::quote(dir / "w.json"),
                               dir);
  ASSERT_EQ(fit.status, 0) << fit.all();
  const auto report = nlohmann::json::parse(bi::read_text(dir / "w.json"));
  ASSERT_TRUE(report.contains("star_sigma"));
  EXPECT_GT(report["star_sigma"]["sigma_x_arcsec"].get<double>(), 0.0);
  const auto inspect = bi::run_cli("inspect " + bi::quote(dir / "w.bin"), dir);
  EXPECT_EQ(inspect.status, 0) << inspect.all();
  EXPECT_NE(inspect.output.find("tag 4 (star weights"), std::string::npos) << inspect.output;
  ASSERT_EQ(bi::run_cli("fit " + bi::quote(campaign) + " --validation " + bi::quote(validation) + " --table " +
                            bi::quote(dir / "p.bin"), dir).status, 0);
  for (const char* kind : {"f64", "f32", "fixed"}) {
    ASSERT_EQ(bi::run_cli("apply --table " + bi::quote(dir / "w.bin") + " " + bi::quote(validation) + " --scalar " + kind +
                              " --out " + bi::quote(dir / "w.csv"), dir).status, 0);
    std::istringstream in(bi::read_text(dir / "w.csv"));
    std::string header, row;
    std::getline(in, header);
    while (!header.empty() && header[0] == '#') std::getline(in, header);
    EXPECT_NE(header.find(",status_names,sigma_x_arcsec,sigma_y_arcsec"), std::string::npos) << header;
    ASSERT_TRUE(std::getline(in, row));
    const double sy = std::stod(row.substr(row.rfind(',') + 1));
    EXPECT_GT(sy, 0.0) << kind << ": " << row;
    EXPECT_LT(sy, 256.0) << kind;
  }
  ASSERT_EQ(bi::run_cli("apply --table " + bi::quote(dir / "p.bin") + " " + bi::quote(validation) + " --out " +
                            bi::quote(dir / "p.csv"), dir).status, 0);
  EXPECT_EQ(bi::read_text(dir / "p.csv").find("sigma_x_arcsec"), std::string::npos) << "a table without weights";
}
