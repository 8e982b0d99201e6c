// Pixel-phase (S-curve) compensation from a sub-pixel scan: the sampled-PSF
// centroider of the "physical" preset, the scan reader, the fit, its bars,
// and the refusals of scans that cannot determine it.
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include <Eigen/Geometry>
#include <nlohmann/json.hpp>

#include "starcal/common/table_scurve_block.hpp"
#include "starcal/flight/table_decoder.hpp"
#include "starcal/ground/fit/fit_command.hpp"
#include "starcal/ground/core/geometry.hpp"
#include "starcal/ground/fit/scurve_fit.hpp"
#include "starcal/ground/sim/simulator.hpp"

namespace {

using namespace starcal::ground;
namespace fs = std::filesystem;

std::vector<std::size_t> line_numbers(std::size_t n) {
  std::vector<std::size_t> lines(n);
  for (std::size_t k = 0; k < n; ++k) lines[k] = k + 3;  // a comment and a header first
  return lines;
}

Campaign campaign_of(const SimulatedCampaign& sim) {
  return build_campaign(sim.campaign, line_numbers(sim.campaign.size()), "campaign.csv");
}

Scan scan_of(const SimulatedScan& s) { return build_scan(s.rows, line_numbers(s.rows.size()), "scan.csv"); }

std::vector<TurntablePoint> validation_of(const SimulatedCampaign& sim) {
  std::vector<TurntablePoint> v;
  for (const auto& r : sim.validation) v.push_back({r.azimuth_deg, r.elevation_deg, r.x_px, r.y_px, 1, 0});
  return v;
}

FitOptions cheap_options() {
  FitOptions o;
  o.methods = {"polynomial", "zone"};  // the neural net is not what this measures
  return o;
}

AxisFigures true_frame(const CalibrationFit& fit, const SimulatedCampaign& sim, const starcal::common::ScurveModel* sc) {
  return true_frame_figures(fit, sim.validation, sim.validation_true_direction, sc);
}

/// RMS over uniformly spaced TRUE phases of (fitted − true) correction at a
/// site, per axis: where stars appear, not where the table has nodes.
Eigen::Vector2d truth_rms(const SensorModel& sensor, const starcal::common::ScurveModel& m, double az, double el) {
  const Eigen::Vector3d w = alignment_matrix(sensor.alignment) * turntable_direction(az * kDegToRad, el * kDegToRad);
  const Eigen::Vector2d ideal = pinhole_project(sensor.intrinsics, w);
  const Eigen::Vector2d t = ideal + lens_distortion(sensor, ideal);
  const int n = 240;
  double ssx = 0.0, ssy = 0.0;
  for (int k = 0; k < n; ++k) {
    const double p = (k + 0.5) / n;
    const Eigen::Vector2d q(std::floor(t.x()) + p, std::floor(t.y()) + p);
    const Eigen::Vector2d meas = q + centroid_bias(sensor, q);
    double xc = 0.0, yc = 0.0;
    starcal::common::scurve_apply(m, meas.x(), meas.y(), xc, yc);
    ssx += (xc - q.x()) * (xc - q.x());
    ssy += (yc - q.y()) * (yc - q.y());
  }
  return {std::sqrt(ssx / n), std::sqrt(ssy / n)};
}

TEST(SampledPsf, BiasMatchesTheWindowedCentreOfGravity) {
  // Independent figures for a 3-pixel window: the bias at phases 1/8, 2/8,
  // 3/8, 4/8 (just below the half pixel) for sigma 0.55 and 0.80 px.
  SensorModel s = preset_sensor("physical");
  const double want[2][4] = {{-0.009, -0.020, -0.034, -0.053}, {-0.039, -0.079, -0.122, -0.168}};
  const double sigma[2] = {0.55, 0.80};
  for (int k = 0; k < 2; ++k) {
    s.psf.sigma_axis_px = s.psf.sigma_corner_px = sigma[k];
    for (int i = 0; i < 4; ++i) {
      const double p = (i + 1) / 8.0 - (i == 3 ? 1e-9 : 0.0);
      const Eigen::Vector2d b = centroid_bias(s, Eigen::Vector2d(300.0 + p, 700.0 - p));
      EXPECT_NEAR(b.x(), want[k][i], 1.5e-3) << "sigma " << sigma[k] << " phase " << p;
      EXPECT_NEAR(b.y(), -want[k][i], 1.5e-3) << "sigma " << sigma[k] << " phase " << -p;
    }
    // Zero at a pixel centre, and the jump at the half pixel.
    EXPECT_NEAR(centroid_bias(s, Eigen::Vector2d(300.0, 300.0)).x(), 0.0, 1e-12);
    EXPECT_GT(centroid_bias(s, Eigen::Vector2d(300.5 + 1e-9, 300.0)).x(), 0.04);
  }
  // The preset's sigma grows from the axis to the corners.
  const SensorModel p = preset_sensor("physical");
  EXPECT_NEAR(psf_sigma_px(p, {p.intrinsics.x0_px, p.intrinsics.y0_px}), 0.55, 1e-12);
  EXPECT_NEAR(psf_sigma_px(p, {-0.5, -0.5}), 0.80, 0.02);
}

TEST(ScanReader, SitesAreFoundAndReadLikeCampaigns) {
  const SimulationConfig cfg = preset_config("physical");
  const SimulatedScan s = simulate_scan(preset_sensor("physical"), cfg, ScanConfig{});
  const Scan scan = scan_of(s);
  ASSERT_EQ(scan.sites.size(), 5u);
  for (std::size_t k = 0; k < 5; ++k) {
    EXPECT_EQ(scan.sites[k].points.size(), 144u);
    EXPECT_NEAR(scan.sites[k].azimuth_deg, s.config.sites[k].first, 0.02);
    EXPECT_NEAR(scan.sites[k].noise_x_px, 0.05, 0.005);
  }
}

/// The demo-scale case: physical preset, its default scan.
struct PhysicalCase {
  SimulatedCampaign sim;
  SimulatedScan scan;
  CalibrationFit paper;
  ScurveCompensation comp;
};

const PhysicalCase& physical_case() {
  static const PhysicalCase c = [] {
    PhysicalCase p;
    const SensorModel sensor = preset_sensor("physical");
    const SimulationConfig cfg = preset_config("physical");
    p.sim = simulate(sensor, cfg);
    p.scan = simulate_scan(sensor, cfg, ScanConfig{});
    const auto val = validation_of(p.sim);
    const Campaign c = campaign_of(p.sim);
    p.paper = fit_calibration(c, &val, cheap_options());
    p.comp = compensate_scurve(c, scan_of(p.scan), &val, cheap_options());
    return p;
  }();
  return c;
}

TEST(ScurveCompensation, HalvesTheZoneFigureOnThePhysicalSensor) {
  const auto& c = physical_case();
  const AxisFigures zone = true_frame(c.paper, c.sim, nullptr);
  const AxisFigures comp = true_frame(c.comp.corrected, c.sim, &c.comp.scurve.model);
  std::printf("physical preset, validation 3 sigma (true frame): zone %.2f / %.2f\", zone + S-curve %.2f / %.2f\"\n",
              zone.x_3sigma_arcsec, zone.y_3sigma_arcsec, comp.x_3sigma_arcsec, comp.y_3sigma_arcsec);
  EXPECT_LE(comp.x_3sigma_arcsec, 0.5 * zone.x_3sigma_arcsec);
  EXPECT_LE(comp.y_3sigma_arcsec, 0.5 * zone.y_3sigma_arcsec);
  // The report's figure (fitted frame) tells the same story.
  const MethodResult* z = c.paper.method("zone");
  ASSERT_NE(z, nullptr);
  EXPECT_LE(c.comp.zone_scurve.validation.x_3sigma_arcsec, 0.5 * z->validation.x_3sigma_arcsec);
  EXPECT_LE(c.comp.zone_scurve.validation.y_3sigma_arcsec, 0.5 * z->validation.y_3sigma_arcsec);
  EXPECT_EQ(c.comp.zone_scurve.validation.points, 200u);
  ASSERT_TRUE(c.comp.corrected.model.scurve.has_value());
}

TEST(ScurveCompensation, RecoversTheTrueSCurveAtEverySite) {
  const auto& c = physical_case();
  const SensorModel sensor = preset_sensor("physical");
  const ScurveFit& f = c.comp.scurve;
  EXPECT_TRUE(f.field_dependence);
  EXPECT_GE(f.rounds, 2);
  EXPECT_LT(f.last_change_px, 1e-4);
  ASSERT_EQ(f.sites.size(), c.scan.config.sites.size());
  for (const auto& [az, el] : c.scan.config.sites) {
    const Eigen::Vector2d rms = truth_rms(sensor, f.model, az, el);
    std::printf("site az %.2f el %.2f: fitted - true S-curve rms %.4f / %.4f px (bins %d)\n", az, el, rms.x(), rms.y(),
                f.model.bins);
    EXPECT_LE(rms.x(), 0.005) << az << " " << el;
    EXPECT_LE(rms.y(), 0.005) << az << " " << el;
  }
  // The PSF widens about the TRUE principal point, which the 6 deg core fit
  // misplaces by tens of pixels (it trades against the alignment's tilt): the
  // centre of the field dependence is fitted to the scan, and it lands nearer
  // the truth than the core fit's principal point, within its standard error.
  const auto& ce = f.centre;
  ASSERT_TRUE(ce.fitted) << ce.reason;
  EXPECT_LT(ce.held_out_rms_fitted_px, ce.held_out_rms_principal_px);
  EXPECT_EQ(f.model.centre_x_px, ce.x_px);
  EXPECT_EQ(f.model.centre_y_px, ce.y_px);
  const Eigen::Vector2d truth(sensor.intrinsics.x0_px, sensor.intrinsics.y0_px);
  const double miss = (Eigen::Vector2d(ce.x_px, ce.y_px) - truth).norm();
  const double core_miss = (Eigen::Vector2d(ce.principal_x_px, ce.principal_y_px) - truth).norm();
  std::printf("centre (%.1f, %.1f) +- (%.1f, %.1f) px, %.1f px from the truth; principal point %.1f px from it\n", ce.x_px,
              ce.y_px, ce.fitted_se_x_px, ce.fitted_se_y_px, miss, core_miss);
  EXPECT_LT(miss, core_miss);
  EXPECT_GT(ce.fitted_se_x_px, 0.0);
  EXPECT_GT(ce.fitted_se_y_px, 0.0);
  EXPECT_LT(std::abs(ce.x_px - truth.x()), 3.0 * ce.fitted_se_x_px);
  EXPECT_LT(std::abs(ce.y_px - truth.y()), 3.0 * ce.fitted_se_y_px);
  // About the principal point instead, the worst site is worse.
  ScurveFitOptions about_principal;
  about_principal.fit_centre = false;
  const ScurveFit pp = fit_scurve(campaign_of(c.sim), scan_of(c.scan), cheap_options(), about_principal);
  EXPECT_FALSE(pp.centre.fitted);
  double worst = 0.0, worst_pp = 0.0;
  for (const auto& [az, el] : c.scan.config.sites) {
    const Eigen::Vector2d a = truth_rms(sensor, f.model, az, el), b = truth_rms(sensor, pp.model, az, el);
    std::printf("site az %.2f el %.2f: about the principal point %.4f / %.4f px\n", az, el, b.x(), b.y());
    worst = std::max(worst, a.maxCoeff());
    worst_pp = std::max(worst_pp, b.maxCoeff());
  }
  EXPECT_LT(worst, worst_pp);
  // A real S-curve was there to recover (not a vacuous bar): the uncorrected
  // error is several times the tolerance at every site.
  starcal::common::ScurveModel none = f.model;
  none.x_base.fill(0.0);
  none.x_slope.fill(0.0);
  none.y_base.fill(0.0);
  none.y_slope.fill(0.0);
  for (const auto& [az, el] : c.scan.config.sites) EXPECT_GT(truth_rms(sensor, none, az, el).minCoeff(), 0.02);
  // Standard errors are reported and small against the amplitude.
  for (const auto& s : f.sites) {
    EXPECT_GT(s.amplitude_x_px, 0.04);
    EXPECT_GT(s.correction_se_x_px, 0.0);
    EXPECT_LT(s.correction_se_x_px, 0.005);
    EXPECT_LT(s.residual_rms_x_px, 0.03);
  }
}

TEST(ScurveCompensation, NoSCurveLeavesTheFigureAlone) {
  // A sensor without pixel-phase bias (noise only): the fitted S-curve is
  // noise, and the validation figure moves by at most 3 %.
  const SensorModel sensor = preset_sensor("noise_only");
  SimulationConfig cfg = preset_config("noise_only");
  const SimulatedCampaign sim = simulate(sensor, cfg);
  const SimulatedScan scan = simulate_scan(sensor, cfg, ScanConfig{});
  const auto val = validation_of(sim);
  const Campaign c = campaign_of(sim);
  const CalibrationFit paper = fit_calibration(c, &val, cheap_options());
  const ScurveCompensation comp = compensate_scurve(c, scan_of(scan), &val, cheap_options());
  const AxisFigures a = true_frame(paper, sim, nullptr);
  const AxisFigures b = true_frame(comp.corrected, sim, &comp.scurve.model);
  std::printf("noise_only: zone %.3f / %.3f\", zone + S-curve %.3f / %.3f\"\n", a.x_3sigma_arcsec, a.y_3sigma_arcsec,
              b.x_3sigma_arcsec, b.y_3sigma_arcsec);
  EXPECT_NEAR(b.x_3sigma_arcsec, a.x_3sigma_arcsec, 0.03 * a.x_3sigma_arcsec);
  EXPECT_NEAR(b.y_3sigma_arcsec, a.y_3sigma_arcsec, 0.03 * a.y_3sigma_arcsec);
}

std::string refusal(const SimulatedScan& s, const Campaign& c) {
  try {
    (void)compensate_scurve(c, scan_of(s), nullptr, cheap_options());
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

TEST(ScurveCompensation, RefusesScansThatCannotDetermineIt) {
  const SensorModel sensor = preset_sensor("physical");
  SimulationConfig cfg = preset_config("physical");
  cfg.lattice = 6;
  cfg.frames = 4;
  cfg.validation_points = 0;
  const Campaign c = campaign_of(simulate(sensor, cfg));
  // 3 x 3 steps at one site: a quarter of a pixel.
  ScanConfig small;
  small.sites = {{0.0, 0.0}};
  small.steps = 3;
  const std::string e1 = refusal(simulate_scan(sensor, cfg, small), c);
  EXPECT_NE(e1.find("scan.csv:3:"), std::string::npos) << e1;
  EXPECT_NE(e1.find("cannot determine the S-curve"), std::string::npos) << e1;
  // Enough steps but too short a span (steps of 1/48 px).
  ScanConfig fine;
  fine.sites = {{0.0, 0.0}};
  fine.step_px = 1.0 / 48.0;
  const std::string e2 = refusal(simulate_scan(sensor, cfg, fine), c);
  EXPECT_NE(e2.find("spans"), std::string::npos) << e2;
  // A single full site is enough (one shape for the field).
  ScanConfig one;
  one.sites = {{0.0, 0.0}};
  one.frames = 4;
  EXPECT_EQ(refusal(simulate_scan(sensor, cfg, one), c), "");
  // Sites off the detector: the centroids (and the poses) lie outside.
  SimulatedScan off = simulate_scan(sensor, cfg, one);
  for (auto& r : off.rows) {
    r.azimuth_deg += 15.0;
    r.x_px += 1100.0;
  }
  const std::string e3 = refusal(off, c);
  EXPECT_NE(e3.find("scan.csv:3:"), std::string::npos) << e3;
  EXPECT_NE(e3.find("off the"), std::string::npos) << e3;
  // Poses the campaign's calibration puts off the detector, centroids faked on it.
  SimulatedScan pose = simulate_scan(sensor, cfg, one);
  for (auto& r : pose.rows) r.azimuth_deg += 20.0;
  const std::string e4 = refusal(pose, c);
  EXPECT_NE(e4.find("off the detector by the campaign"), std::string::npos) << e4;
}

TEST(ScurveCompensation, OneSiteKeepsThePrincipalPointAsCentre) {
  // One site cannot tell how the S-curve changes over the field, so neither
  // its slope on rho2 nor the centre of rho2 is fitted.
  const SensorModel sensor = preset_sensor("physical");
  SimulationConfig cfg = preset_config("physical");
  cfg.lattice = 6;
  cfg.frames = 4;
  cfg.validation_points = 0;
  const Campaign c = campaign_of(simulate(sensor, cfg));
  ScanConfig one;
  one.sites = {{0.0, 0.0}};
  one.frames = 4;
  const ScurveFit f = fit_scurve(c, scan_of(simulate_scan(sensor, cfg, one)), cheap_options());
  EXPECT_FALSE(f.field_dependence);
  EXPECT_FALSE(f.centre.fitted);
  EXPECT_FALSE(f.centre.candidates_evaluated);
  EXPECT_EQ(f.model.centre_x_px, f.intrinsics.x0_px);
  EXPECT_EQ(f.model.centre_y_px, f.intrinsics.y0_px);
}

// ---- through the command line ----

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

std::uint64_t fnv1a(const std::string& s) {
  std::uint64_t h = 0xcbf29ce484222325ull;
  for (unsigned char ch : s) h = (h ^ ch) * 0x100000001b3ull;
  return h;
}

int run(const std::string& args, const fs::path& dir) {
  const std::string cmd = std::string("'") + STARCAL_CLI + "' " + args + " >'" + (dir / "stdout").string() + "' 2>'" +
                          (dir / "stderr").string() + "'";
  const int st = std::system(cmd.c_str());
  return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

struct Scratch {
  fs::path dir;
  explicit Scratch(const std::string& tag) {
    dir = fs::temp_directory_path() / ("starcal-scurve-" + tag + "-" + std::to_string(::getpid()));
    fs::remove_all(dir);
    fs::create_directories(dir);
  }
  ~Scratch() {
    std::error_code ec;
    fs::remove_all(dir, ec);
  }
};

/// A fit whose S-curve was left out: every `scurve_rejected` key of report r
/// is documented, and the table t.bin in d is the one `base` writes without a
/// scan (plain.bin), byte for byte.
void expect_left_out_of_the_table(const nlohmann::json& r, const std::string& base, const fs::path& d) {
  const std::string doc = slurp(fs::path(STARCAL_SOURCE_DIR) / "docs" / "conventions.md");
  for (auto it = r["scurve_rejected"].begin(); it != r["scurve_rejected"].end(); ++it) {
    const std::string k = "scurve_rejected." + it.key();
    EXPECT_NE(doc.find("`" + k + "`"), std::string::npos) << "docs/conventions.md lacks `" << k << "`";
  }
  ASSERT_EQ(run(base + " --table '" + (d / "plain.bin").string() + "' --report '" + (d / "plain.json").string() + "'", d), 0);
  EXPECT_EQ(slurp(d / "t.bin"), slurp(d / "plain.bin")) << "the table carries the S-curve that was left out";
}

TEST(ScurveCli, EarlierPresetsAndTablesAreUnchanged) {
  Scratch s("unchanged");
  const fs::path d = s.dir;
  // FNV-1a of what `simulate` (paper, seed 1) and `fit` of a small paper
  // campaign wrote before the physical preset and the scan existed.
  ASSERT_EQ(run("simulate --out '" + (d / "paper").string() + "'", d), 0);
  EXPECT_EQ(fnv1a(slurp(d / "paper" / "campaign.csv")), 0x6f35c6f921d51737ull);
  EXPECT_EQ(fnv1a(slurp(d / "paper" / "validation.csv")), 0x9836515463bb6939ull);
  // (truth.json: the value after the ground layout moved the simulator's
  // header, whose path the file names; only that string changed.)
  EXPECT_EQ(fnv1a(slurp(d / "paper" / "truth.json")), 0xe87c12189bc3757eull);
  EXPECT_FALSE(fs::exists(d / "paper" / "scan.csv"));
  ASSERT_EQ(run("simulate --out '" + (d / "small").string() + "' --lattice 6 --frames 4 --validation-points 40", d), 0);
  ASSERT_EQ(run("fit '" + (d / "small" / "campaign.csv").string() + "' --validation '" +
                    (d / "small" / "validation.csv").string() + "' --table '" + (d / "t.bin").string() +
                    "' --report '" + (d / "r.json").string() + "'",
                d),
            0);
  EXPECT_EQ(fnv1a(slurp(d / "t.bin")), 0x3cab3169ac9ede57ull);
  EXPECT_EQ(slurp(d / "r.json").find("zone_scurve"), std::string::npos);
}

TEST(ScurveCli, AScanFromAnotherSensorIsLeftOutOfTheTable) {
  // The paper preset's scan passes every check of the scan itself, but its
  // S-curve makes the physical sensor's validation figure worse: the table is
  // the paper's (byte for byte the fit without a scan), and stderr and the
  // report (scurve_rejected, documented) say why.
  Scratch s("other-sensor");
  const fs::path d = s.dir;
  for (const char* preset : {"physical", "paper"}) {
    ASSERT_EQ(run(std::string("simulate --preset ") + preset + " --out '" + (d / preset).string() +
                      "' --lattice 6 --frames 6 --validation-points 60 --scan --scan-frames 4",
                  d),
              0)
        << slurp(d / "stderr");
  }
  const std::string base = "fit '" + (d / "physical" / "campaign.csv").string() + "' --validation '" +
                           (d / "physical" / "validation.csv").string() + "' --quiet";
  ASSERT_EQ(run(base + " --table '" + (d / "t.bin").string() + "' --report '" + (d / "r.json").string() +
                    "' --scurve-scan '" + (d / "paper" / "scan.csv").string() + "'",
                d),
            0)
      << slurp(d / "stderr");
  EXPECT_NE(slurp(d / "stderr").find("does not lower the zone model's held-out figure"), std::string::npos)
      << slurp(d / "stderr");
  const auto r = nlohmann::json::parse(slurp(d / "r.json"));
  EXPECT_FALSE(r["methods"].contains("zone_scurve"));
  EXPECT_FALSE(r.contains("scurve"));
  ASSERT_TRUE(r.contains("scurve_rejected"));
  EXPECT_GT(r["scurve_rejected"]["zone_scurve_x_3sigma_arcsec"].get<double>() +
                r["scurve_rejected"]["zone_scurve_y_3sigma_arcsec"].get<double>(),
            r["scurve_rejected"]["zone_x_3sigma_arcsec"].get<double>() +
                r["scurve_rejected"]["zone_y_3sigma_arcsec"].get<double>());
  expect_left_out_of_the_table(r, base, d);
}

TEST(ScurveCli, AScanPositionWithADroppedFrameIsReported) {
  Scratch s("dropped-frame");
  const fs::path d = s.dir, sim = d / "sim";
  ASSERT_EQ(run("simulate --preset physical --out '" + sim.string() +
                    "' --lattice 6 --frames 6 --validation-points 60 --scan --scan-frames 4",
                d),
            0)
      << slurp(d / "stderr");
  const std::string base = "fit '" + (sim / "campaign.csv").string() + "' --quiet --table '" + (d / "t.bin").string() +
                           "' --report '" + (d / "r.json").string() + "' --scurve-scan ";
  ASSERT_EQ(run(base + "'" + (sim / "scan.csv").string() + "'", d), 0) << slurp(d / "stderr");
  EXPECT_TRUE(nlohmann::json::parse(slurp(d / "r.json"))["scan_short_positions"].empty());
  // Drop the 10th frame row (a position in the middle of the first site).
  std::istringstream in(slurp(sim / "scan.csv"));
  std::string line, text;
  int data_row = 0;
  while (std::getline(in, line)) {
    const bool data = !line.empty() && line[0] != '#' && line.rfind("azimuth", 0) != 0;
    if (data && ++data_row == 10) continue;
    text += line + "\n";
  }
  std::ofstream(d / "dropped.csv") << text;
  ASSERT_EQ(run(base + "'" + (d / "dropped.csv").string() + "'", d), 0) << slurp(d / "stderr");
  const std::string err = slurp(d / "stderr");
  EXPECT_NE(err.find("dropped.csv:"), std::string::npos) << err;
  EXPECT_NE(err.find("a dropped frame"), std::string::npos) << err;
  const auto r = nlohmann::json::parse(slurp(d / "r.json"));
  ASSERT_EQ(r["scan_short_positions"].size(), 1u) << r["scan_short_positions"].dump();
  EXPECT_EQ(r["scan_short_positions"][0]["frames"], 3);
  EXPECT_EQ(r["scan_short_positions"][0]["site_frames"], 4);
  const std::string doc = slurp(fs::path(STARCAL_SOURCE_DIR) / "docs" / "conventions.md");
  for (const char* k : {"scan_short_positions", "scan_short_positions[].line", "scan_short_positions[].frames",
                        "scan_short_positions[].site_frames"}) {
    EXPECT_NE(doc.find(std::string("`") + k + "`"), std::string::npos) << k;
  }
}

TEST(ScurveCli, FitWithAScanAndItsRefusals) {
  Scratch s("cli");
  const fs::path d = s.dir, sim = d / "sim";
  ASSERT_EQ(run("simulate --preset physical --out '" + sim.string() +
                    "' --lattice 6 --frames 6 --validation-points 60 --scan --scan-frames 4",
                d),
            0)
      << slurp(d / "stderr");
  ASSERT_TRUE(fs::exists(sim / "scan.csv"));
  const std::string truth = slurp(sim / "truth.json");
  EXPECT_NE(truth.find("\"x_correction_px\""), std::string::npos);
  EXPECT_NE(truth.find("\"psf_sigma_px\""), std::string::npos);
  const std::string base = "fit '" + (sim / "campaign.csv").string() + "' --validation '" +
                           (sim / "validation.csv").string() + "' --table '" + (d / "t.bin").string() +
                           "' --report '" + (d / "r.json").string() + "'";
  ASSERT_EQ(run(base + " --scurve-scan '" + (sim / "scan.csv").string() + "'", d), 0) << slurp(d / "stderr");
  const auto r = nlohmann::json::parse(slurp(d / "r.json"));
  ASSERT_TRUE(r["methods"].contains("zone_scurve"));
  EXPECT_TRUE(r["methods"]["zone_scurve"]["validation"].contains("x_3sigma_arcsec"));
  EXPECT_TRUE(r["methods"]["zone_scurve"]["train"].contains("y_3sigma_arcsec"));
  EXPECT_LT(r["methods"]["zone_scurve"]["validation"]["x_3sigma_arcsec"].get<double>(),
            r["methods"]["zone"]["validation"]["x_3sigma_arcsec"].get<double>());
  EXPECT_EQ(r["scurve"]["sites"].size(), 5u);
  EXPECT_TRUE(r["scurve"].contains("held_out_rms_px"));
  EXPECT_TRUE(r["scurve"]["standard_errors"].contains("x_base_px"));
  // The centre of the field dependence and its candidates, every key of them
  // documented in docs/conventions.md.
  ASSERT_TRUE(r["scurve"]["centre_fitted"].is_boolean());
  ASSERT_EQ(r["scurve"]["centre_candidates"].size(), 2u);
  EXPECT_EQ(r["scurve"]["centre_standard_error_px"].is_null(), !r["scurve"]["centre_fitted"].get<bool>());
  const std::string doc = slurp(fs::path(STARCAL_SOURCE_DIR) / "docs" / "conventions.md");
  std::vector<std::string> keys;
  const auto walk = [&](const auto& self, const nlohmann::json& j, const std::string& path) -> void {
    if (j.is_object()) {
      for (auto it = j.begin(); it != j.end(); ++it) self(self, it.value(), path + "." + it.key());
    } else if (j.is_array() && !j.empty() && j.front().is_object()) {
      for (const auto& e : j) self(self, e, path + "[]");
    } else {
      keys.push_back(path);
    }
  };
  for (auto it = r["scurve"].begin(); it != r["scurve"].end(); ++it) {
    if (it.key().rfind("centre", 0) == 0) walk(walk, it.value(), "scurve." + it.key());
  }
  EXPECT_GE(keys.size(), 10u);
  for (const auto& k : keys) EXPECT_NE(doc.find("`" + k + "`"), std::string::npos) << "docs/conventions.md lacks `" << k << "`";
  // Bad scans: refused with the file (and line), nothing written.
  auto expect_refused = [&](const std::string& name, const std::string& text, const std::string& want) {
    const fs::path scan = d / (name + ".csv");
    std::ofstream(scan) << text;
    const fs::path out = d / ("out-" + name);
    fs::create_directories(out);
    const int rc = run("fit '" + (sim / "campaign.csv").string() + "' --table '" + (out / "t.bin").string() +
                           "' --report '" + (out / "r.json").string() + "' --scurve-scan '" + scan.string() + "'",
                       d);
    EXPECT_NE(rc, 0) << name;
    const std::string err = slurp(d / "stderr");
    EXPECT_NE(err.find(scan.string() + ":" + want), std::string::npos) << name << ": " << err;
    EXPECT_TRUE(fs::is_empty(out)) << name;
  };
  const std::string head = "azimuth_deg,elevation_deg,x_px,y_px\n";
  std::string scan_text = slurp(sim / "scan.csv");
  expect_refused("nan", head + "0,0,512.1,nan\n0,0,512.1,512.2\n", "2: ");
  expect_refused("junk", head + "0,0,512.1,512.2\n0,0,512.1\n", "3: ");
  // The first 3 x 3 positions of the centre site (4 frames each, 12 el steps per az step).
  std::string small = head;
  {
    std::istringstream in(scan_text);
    std::string line;
    int row = 0;
    while (std::getline(in, line)) {
      if (line.empty() || line[0] == '#' || line[0] == 'a') continue;
      const int pos = row / 4, ia = pos / 12, ie = pos % 12;
      if (ia < 3 && ie < 3) small += line + "\n";
      ++row;
      if (ia >= 3) break;
    }
  }
  expect_refused("three", small, "2: the scan cannot determine the S-curve");
}

/// The decision of each runtime on the table at p.
template <typename S>
starcal::common::TableStatus load_as(const fs::path& p) {
  const std::string b = slurp(p);
  auto t = std::make_unique<starcal::flight::CoefficientTable<S, 16, 16>>();
  const auto st = starcal::flight::decode_table(reinterpret_cast<const std::uint8_t*>(b.data()), b.size(), *t);
  if (st == starcal::common::TableStatus::kOk) {
    EXPECT_LE(t->info.scurve_phase_slope_q8, 16u * 256u) << p;
  }
  return st;
}

// The fitter never writes a table the runtime refuses: the tables it fits
// from simulated scans of every preset (two seeds each; the physical
// preset's undersampled PSF gives the steepest S-curves, about 2.5-5 px/px)
// load in every runtime (the physical preset's in every stored kind), and
// the phase slope the report gives is within the runtimes' limit.
TEST(ScurveCli, TablesFittedFromEveryPresetLoadInEveryRuntime) {
  Scratch s("presets");
  const fs::path d = s.dir;
  using starcal::common::TableStatus;
  double steepest = 0.0;
  for (const char* preset : {"paper", "wide30", "noise_only", "physical"}) {
    for (int seed : {2, 3}) {
      const fs::path sim = d / (std::string(preset) + std::to_string(seed));
      ASSERT_EQ(run(std::string("simulate --preset ") + preset + " --seed " + std::to_string(seed) + " --out '" +
                        sim.string() + "' --lattice 6 --frames 6 --validation-points 60 --scan --scan-frames 4",
                    d),
                0)
          << slurp(d / "stderr");
      // Every stored kind for the steepest preset, f64 for the others.
      const bool physical = std::string(preset) == "physical";
      for (const char* kind : {"f64", "f32", "fixed"}) {
        if (!physical && std::string(kind) != "f64") continue;
        const fs::path t = sim / (std::string(kind) + ".bin"), r = sim / (std::string(kind) + ".json");
        ASSERT_EQ(run("fit '" + (sim / "campaign.csv").string() + "' --validation '" + (sim / "validation.csv").string() +
                          "' --scurve-scan '" + (sim / "scan.csv").string() + "' --scalar " + kind + " --table '" +
                          t.string() + "' --report '" + r.string() + "' --quiet",
                      d),
                  0)
            << preset << " " << seed << " " << kind << ": " << slurp(d / "stderr");
        EXPECT_EQ(load_as<double>(t), TableStatus::kOk) << preset << " " << seed << " " << kind;
        EXPECT_EQ(load_as<float>(t), TableStatus::kOk) << preset << " " << seed << " " << kind;
        EXPECT_EQ(load_as<starcal::flight::FixedPx>(t), TableStatus::kOk) << preset << " " << seed << " " << kind;
        const auto j = nlohmann::json::parse(slurp(r));
        if (j.contains("scurve")) {
          const double slope = j["scurve"]["phase_slope_px_per_px"].get<double>();
          EXPECT_LE(slope, starcal::common::kScurveMaxPhaseSlope) << preset << " " << seed;
          steepest = std::max(steepest, slope);
        }
      }
    }
  }
  std::printf("  steepest fitted S-curve: %.3f px/px\n", steepest);
  EXPECT_GT(steepest, 1.0);  // the physical preset's S-curves are in the table
}

// A centroider that pulls every centroid to a quarter of its distance from
// the pixel centre (a PSF far narrower than a pixel): the S-curve fitted from
// its scan changes by about 60 px per px of centroid, which no runtime
// loads. The fit leaves it out (stderr and scurve_rejected say why, with
// the phase slope), and the table is the one without a scan, byte for byte.
// (This S-curve also makes the held-out figures worse, so the held-out rule
// alone would leave it out too, without saying that no runtime loads it; the
// phase-slope check runs first. On the fit without that check the test
// fails on the reason and the phase slope, not on the table.)
TEST(ScurveCli, AScanWhoseScurveIsTooSteepIsLeftOutOfTheTable) {
  Scratch s("steep");
  const fs::path d = s.dir, sim = d / "sim";
  ASSERT_EQ(run("simulate --preset physical --seed 3 --out '" + sim.string() +
                    "' --lattice 6 --frames 6 --validation-points 60 --scan --scan-frames 4",
                d),
            0)
      << slurp(d / "stderr");
  std::istringstream in(slurp(sim / "scan.csv"));
  std::string line, text;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#' || line.rfind("azimuth", 0) == 0) {
      text += line + "\n";
      continue;
    }
    std::vector<std::string> f;
    std::istringstream cells(line);
    for (std::string c; std::getline(cells, c, ',');) f.push_back(c);
    ASSERT_EQ(f.size(), 4u) << line;
    for (std::size_t i : {std::size_t{2}, std::size_t{3}}) {
      const double v = std::stod(f[i]), n = std::floor(v + 0.5);
      char b[64];
      std::snprintf(b, sizeof b, "%.10f", n + 0.25 * (v - n));
      f[i] = b;
    }
    text += f[0] + "," + f[1] + "," + f[2] + "," + f[3] + "\n";
  }
  std::ofstream(d / "steep.csv") << text;
  const std::string base = "fit '" + (sim / "campaign.csv").string() + "' --validation '" +
                           (sim / "validation.csv").string() + "' --quiet";
  ASSERT_EQ(run(base + " --table '" + (d / "t.bin").string() + "' --report '" + (d / "r.json").string() +
                    "' --scurve-scan '" + (d / "steep.csv").string() + "'",
                d),
            0)
      << slurp(d / "stderr");
  const std::string err = slurp(d / "stderr");
  EXPECT_NE(err.find("steep.csv: the S-curve from the scan changes by"), std::string::npos) << err;
  EXPECT_NE(err.find("px/px every runtime accepts"), std::string::npos) << err;
  const auto r = nlohmann::json::parse(slurp(d / "r.json"));
  EXPECT_FALSE(r.contains("scurve"));
  ASSERT_TRUE(r.contains("scurve_rejected"));
  EXPECT_GT(r["scurve_rejected"]["phase_slope_px_per_px"].get<double>(), starcal::common::kScurveMaxPhaseSlope);
  expect_left_out_of_the_table(r, base, d);
}

// A fitted S-curve steeper than the runtimes accept is left out of the
// table (with the reason), by the same limit the runtimes check at load.
TEST(ScurveFitCheck, AScurveSteeperThanTheRuntimesAcceptIsLeftOut) {
  ScurveFit f;
  f.model.bins = 64;
  f.model.inv_radius2 = 1.0 / (512.0 * 512.0 * 2.0);
  f.model.centre_x_px = f.model.centre_y_px = 511.5;
  for (std::size_t k = 0; k < 64u; ++k) f.model.x_base[k] = (k % 2u == 0u) ? 0.125 : -0.125;
  f.phase_slope_px_per_px = starcal::common::scurve_phase_slope(f.model, 1024.0, 1024.0);
  EXPECT_EQ(f.phase_slope_px_per_px, starcal::common::kScurveMaxPhaseSlope);
  EXPECT_FALSE(scurve_phase_slope_rejection(f).has_value());
  for (std::size_t k = 0; k < 64u; ++k) f.model.x_base[k] *= 1.01;
  f.phase_slope_px_per_px = starcal::common::scurve_phase_slope(f.model, 1024.0, 1024.0);
  const auto why = scurve_phase_slope_rejection(f);
  ASSERT_TRUE(why.has_value());
  EXPECT_NE(why->find("16.16 px of correction per px of centroid"), std::string::npos) << *why;
  EXPECT_NE(why->find("written without the S-curve"), std::string::npos) << *why;
}

}  // namespace
