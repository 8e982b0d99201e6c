// Recalibration from identified stars (ground/recal): recovery of each
// parameter from synthetic stars, rejection of misidentified stars, the
// refusals, ERFA's aberration, the recalibrated table in every runtime, and
// the k-fold hold-out's separation of fitted and scored frames.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <memory>
#include <random>
#include <set>
#include <string>
#include <vector>

#include <Eigen/Geometry>
#include <nlohmann/json.hpp>

#include "starcal/common/table_header.hpp"
#include "starcal/flight/fixed_convert.hpp"
#include "starcal/flight/runtime.hpp"
#include "starcal/ground/recal/apparent_place.hpp"
#include "starcal/ground/recal/recal_table.hpp"
#include "starcal/ground/recal/recalibrate.hpp"
#include "starcal/ground/table/report_trace.hpp"
#include "starcal/ground/table/table_report.hpp"
#include "support/cli_contract.hpp"
#include "support/report_keys.hpp"
#include "support/synthetic_table.hpp"

namespace {

namespace g = starcal::ground;
namespace sf = starcal::flight;
namespace sc = starcal::common;
using starcal::badinput::quote;
using starcal::badinput::read_bytes;
using starcal::badinput::read_text;
using starcal::badinput::run_cli;
using starcal::badinput::TempDir;
using starcal::badinput::write_text;

constexpr std::size_t kCap = sc::kMaxMeshDim;
constexpr double kArcsec = 206264.80624709636;
constexpr int kW = 1024, kH = 1024;
constexpr double kF0 = 3000.0;  // nominal focal length of the synthetic tracker (a 19.5° field)

struct Synthetic {
  std::string csv;
  std::set<std::size_t> misidentified_lines;
};

struct SynthOptions {
  g::OpticsDelta truth;
  int frames = 60;
  int stars = 40;
  double noise_px = 0.05;
  double misidentified = 0.0;  ///< fraction of stars given a wrong catalogue place
  std::uint32_t seed = 7;
};

/// Stars seen by a tracker whose optics are the nominal pinhole plus
/// `truth`, at random attitudes, as an observations CSV. The true vector of
/// a centroid is the model's own (optics_change.hpp) on the nominal table.
Synthetic synthesize(const SynthOptions& o) {
  const auto base = g::nominal_table(kW, kH, kF0, 0.5 * (kW - 1), 0.5 * (kH - 1));
  auto t = std::make_unique<sf::CoefficientTable<double, kCap, kCap>>();
  EXPECT_EQ(sf::decode_table(base.data(), base.size(), *t), sc::TableStatus::kOk);
  std::mt19937 rng(o.seed);
  std::uniform_real_distribution<double> ux(0.0, kW - 1.0), uy(0.0, kH - 1.0), u01(0.0, 1.0);
  std::normal_distribution<double> noise(0.0, o.noise_px);
  Synthetic s;
  s.csv = "frame,x_px,y_px,ra_deg,dec_deg\n";
  std::size_t line = 1;
  for (int f = 0; f < o.frames; ++f) {
    // A uniformly random attitude: a normalised 4-D Gaussian quaternion.
    std::normal_distribution<double> n01(0.0, 1.0);
    Eigen::Quaterniond q(Eigen::Vector4d(n01(rng), n01(rng), n01(rng), n01(rng)).normalized());
    const Eigen::Matrix3d c = q.toRotationMatrix();
    for (int k = 0; k < o.stars; ++k) {
      const double x = ux(rng), y = uy(rng);
      g::BaseStar b{x, y, t->f, t->x0, t->y0, x * t->inv_scale - t->centre_xs, y * t->inv_scale - t->centre_ys};
      Eigen::Vector3d r = c.transpose() * g::recalibrated_vector(b, o.truth);
      ++line;
      if (u01(rng) < o.misidentified) {
        // A neighbour 0.1°..0.5° away taken for the star.
        const Eigen::Vector3d axis = r.unitOrthogonal();
        const double ang = (0.1 + 0.4 * u01(rng)) * M_PI / 180.0;
        r = Eigen::AngleAxisd(2.0 * M_PI * u01(rng), r) * (Eigen::AngleAxisd(ang, axis) * r);
        s.misidentified_lines.insert(line);
      }
      double ra = std::atan2(r.y(), r.x()) * 180.0 / M_PI;
      if (ra < 0.0) ra += 360.0;
      const double dec = std::asin(std::clamp(r.z(), -1.0, 1.0)) * 180.0 / M_PI;
      char buf[160];
      std::snprintf(buf, sizeof buf, "%d,%.5f,%.5f,%.12f,%.12f\n", f, x + noise(rng), y + noise(rng), ra, dec);
      s.csv += buf;
    }
  }
  return s;
}

g::RecalibrationResult run_nominal(const TempDir& d, const Synthetic& s, g::FreeParameters free = {}) {
  write_text(d / "obs.csv", s.csv);
  g::RecalibrateOptions o;
  o.observations = {d / "obs.csv"};
  o.focal_px = kF0;
  o.detector_width = kW;
  o.detector_height = kH;
  o.free = free;
  return g::recalibrate(o);
}

double se(const g::OpticsFit& f, int k) { return std::sqrt(f.covariance(k, k)); }

// ---- recovery ------------------------------------------------------------------

TEST(Recalibrate, RecoversAFocalLengthChange) {
  TempDir d("recal-f");
  SynthOptions o;
  o.truth.df_px = 0.75;  // 250 ppm
  const auto r = run_nominal(d, synthesize(o));
  EXPECT_NEAR(r.fit.change.df_px, 0.75, 4.0 * se(r.fit, 0));
  EXPECT_LT(se(r.fit, 0), 0.05);
  EXPECT_NEAR(r.fit.change.df_px, 0.75, 0.1);
  EXPECT_LT(r.holdout.after.x_3sigma_arcsec, r.holdout.before.x_3sigma_arcsec);
}

TEST(Recalibrate, RecoversAPrincipalPointChange) {
  TempDir d("recal-pp");
  SynthOptions o;
  o.truth.dx0_px = 2.0;
  o.truth.dy0_px = -1.5;
  o.frames = 120;
  const auto r = run_nominal(d, synthesize(o));
  EXPECT_NEAR(r.fit.change.dx0_px, 2.0, 4.0 * se(r.fit, 1));
  EXPECT_NEAR(r.fit.change.dy0_px, -1.5, 4.0 * se(r.fit, 2));
  EXPECT_LT(se(r.fit, 1), 0.5);
  EXPECT_NEAR(r.fit.change.df_px, 0.0, 4.0 * se(r.fit, 0));
}

TEST(Recalibrate, RecoversARadialTerm) {
  TempDir d("recal-k");
  SynthOptions o;
  o.truth.radial_px = 0.6;
  const auto r = run_nominal(d, synthesize(o));
  EXPECT_NEAR(r.fit.change.radial_px, 0.6, 4.0 * se(r.fit, 3));
  EXPECT_LT(se(r.fit, 3), 0.1);
  EXPECT_NEAR(r.fit.change.df_px, 0.0, 4.0 * se(r.fit, 0));
}

TEST(Recalibrate, RecoversAllTogetherAndReportsTheirCorrelation) {
  TempDir d("recal-all");
  SynthOptions o;
  o.truth = {0.6, 1.0, -0.8, 0.4};
  o.frames = 120;
  const auto r = run_nominal(d, synthesize(o));
  const double want[4] = {0.6, 1.0, -0.8, 0.4};
  const double got[4] = {r.fit.change.df_px, r.fit.change.dx0_px, r.fit.change.dy0_px, r.fit.change.radial_px};
  for (int k = 0; k < 4; ++k) EXPECT_NEAR(got[k], want[k], 4.0 * se(r.fit, k)) << r.fit.names[static_cast<std::size_t>(k)];
  // f and the radial term trade against each other (both scale the field).
  const double corr = r.fit.covariance(0, 3) / (se(r.fit, 0) * se(r.fit, 3));
  EXPECT_GT(std::fabs(corr), 0.5);
  // Only the focal length free: the radial term is fixed at zero.
  const auto f_only = run_nominal(d, synthesize(o), g::FreeParameters{true, false, false});
  EXPECT_EQ(f_only.fit.change.radial_px, 0.0);
  EXPECT_EQ(f_only.fit.covariance(3, 3), 0.0);
}

// ---- misidentified stars -------------------------------------------------------

TEST(Recalibrate, RejectsMisidentifiedStarsAndCountsThem) {
  TempDir d("recal-misid");
  SynthOptions o;
  o.truth.df_px = 0.75;
  o.misidentified = 0.01;
  o.frames = 80;
  const Synthetic s = synthesize(o);
  ASSERT_GE(s.misidentified_lines.size(), 15u);
  const auto r = run_nominal(d, s);
  std::set<std::size_t> rejected;
  for (const auto& x : r.screening.rejected) rejected.insert(r.observations.rows[x.row].line);
  for (std::size_t line : s.misidentified_lines) EXPECT_TRUE(rejected.count(line)) << "misidentified line " << line << " kept";
  EXPECT_LE(rejected.size(), s.misidentified_lines.size() + 3u);  // hardly a good star dropped
  EXPECT_NEAR(r.fit.change.df_px, 0.75, 4.0 * se(r.fit, 0));
}

// ---- hold-out ---------------------------------------------------------------------

TEST(Recalibrate, KFoldScoresEveryFrameOnceAndNeverOneItFitted) {
  TempDir d("recal-kfold");
  SynthOptions o;
  o.frames = 13;
  o.truth.df_px = 0.5;
  const auto r = run_nominal(d, synthesize(o));
  ASSERT_EQ(r.holdout.folds, 5);
  std::vector<int> scored(r.screening.frames.size(), 0);
  for (int k = 0; k < r.holdout.folds; ++k) {
    const std::set<std::size_t> fit(r.holdout.fitted[static_cast<std::size_t>(k)].begin(), r.holdout.fitted[static_cast<std::size_t>(k)].end());
    for (std::size_t i : r.holdout.scored[static_cast<std::size_t>(k)]) {
      EXPECT_FALSE(fit.count(i)) << "frame " << i << " fitted and scored in fold " << k;
      ++scored[i];
    }
    EXPECT_EQ(fit.size() + r.holdout.scored[static_cast<std::size_t>(k)].size(), r.screening.frames.size());
  }
  for (int n : scored) EXPECT_EQ(n, 1);
  std::size_t stars = 0;
  for (const auto& f : r.screening.frames) stars += f.rows.size();
  EXPECT_EQ(r.holdout.after.stars, stars);
}

// ---- ERFA -----------------------------------------------------------------------

TEST(ApparentPlace, AberrationMatchesTheSofaTestCase) {
  // The IAU SOFA test case of iauAb (t_sofa_c.c), velocity given in km/s.
  const Eigen::Vector3d pnat(-0.76321968546737951, -0.60869453983060384, -0.21676408580639883);
  const double c = 299792.458;
  const Eigen::Vector3d v = c * Eigen::Vector3d(2.1044018893653786e-5, -8.9108923304429319e-5, -3.8633714797716569e-5);
  const Eigen::Vector3d p = g::aberrated_direction(pnat, v, 0.99980921395708788);
  EXPECT_NEAR(p.x(), -0.7631631094219556269, 1e-12);
  EXPECT_NEAR(p.y(), -0.6087553082505590832, 1e-12);
  EXPECT_NEAR(p.z(), -0.2167926269368471279, 1e-12);
}

TEST(ApparentPlace, AberrationAtRightAnglesToTheVelocityIsArcsinBeta) {
  // 30 km/s across the line of sight: sin(θ) = v/c, 20.64″ (the annual constant's size).
  const Eigen::Vector3d p = g::aberrated_direction({0, 0, 1}, {30.0, 0.0, 0.0}, 1.0);
  const double shift = std::acos(p.z()) * kArcsec;
  EXPECT_NEAR(shift, std::asin(30.0 / 299792.458) * kArcsec, 0.01);
  EXPECT_GT(p.x(), 0.0);  // towards the apex
}

// ---- the table ----------------------------------------------------------------------

template <typename Scalar>
std::unique_ptr<sf::CoefficientTable<Scalar, kCap, kCap>> decoded(const std::vector<std::uint8_t>& bytes) {
  auto t = std::make_unique<sf::CoefficientTable<Scalar, kCap, kCap>>();
  EXPECT_EQ(sf::decode_table(bytes.data(), bytes.size(), *t), sc::TableStatus::kOk);
  return t;
}

template <typename Scalar>
Eigen::Vector3d runtime_vector(const std::unique_ptr<sf::CoefficientTable<Scalar, kCap, kCap>>& t, double x, double y) {
  if constexpr (std::is_same_v<Scalar, sf::FixedPx>) {
    const auto r = sf::correct_star(*t, sf::fixed_from_double<16>(x), sf::fixed_from_double<16>(y));
    return {sf::to_double(r.v.x), sf::to_double(r.v.y), sf::to_double(r.v.z)};
  } else {
    const auto r = sf::correct_star(*t, static_cast<Scalar>(x), static_cast<Scalar>(y));
    return {static_cast<double>(r.v.x), static_cast<double>(r.v.y), static_cast<double>(r.v.z)};
  }
}

double angle_arcsec(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b)) * kArcsec;
}

TEST(RecalibratedTable, LoadsInEveryScalarAndGivesTheModelsVectors) {
  auto m = starcal::testing::default_scurve_model();
  const g::OpticsDelta c{0.8, 0.7, -0.4, 0.5};
  for (const sc::ScalarKind kind : {sc::ScalarKind::kF64, sc::ScalarKind::kF32, sc::ScalarKind::kFixed}) {
    const auto base = starcal::testing::pack(m, kind);
    const auto out = g::recalibrated_table(base, c, true);
    const auto check = g::check_table(out);
    EXPECT_EQ(check.as_f64, sc::TableStatus::kOk);
    EXPECT_EQ(check.as_f32, sc::TableStatus::kOk);
    EXPECT_EQ(check.as_fixed, sc::TableStatus::kOk);
    // The base table in double plus the change: what the fit modelled.
    auto bt = std::make_unique<sf::CoefficientTable<double, kCap, kCap>>();
    ASSERT_EQ(sf::decode_table(base.data(), base.size(), *bt), sc::TableStatus::kOk);
    const auto t64 = decoded<double>(out);
    const auto t32 = decoded<float>(out);
    const auto tfx = decoded<sf::FixedPx>(out);
    double worst_model = 0.0, worst_f32 = 0.0, worst_fixed = 0.0;
    std::mt19937 rng(3);
    std::uniform_real_distribution<double> u(0.0, 1023.0);
    for (int k = 0; k < 400; ++k) {
      const double x = u(rng), y = u(rng);
      const auto r = sf::correct_star(*bt, x, y);
      double xs = x, ys = y;
      sf::detail::scurve_correct(bt->scurve, xs, ys);  // the polynomial's coordinates, as the runtime forms them
      const g::BaseStar b{r.x_px, r.y_px, bt->f, bt->x0, bt->y0, xs * bt->inv_scale - bt->centre_xs, ys * bt->inv_scale - bt->centre_ys};
      const Eigen::Vector3d model = g::recalibrated_vector(b, c);
      const Eigen::Vector3d v64 = runtime_vector(t64, x, y);
      worst_model = std::max(worst_model, angle_arcsec(model, v64));
      worst_f32 = std::max(worst_f32, angle_arcsec(v64, runtime_vector(t32, x, y)));
      worst_fixed = std::max(worst_fixed, angle_arcsec(v64, runtime_vector(tfx, x, y)));
    }
    const char* name = kind == sc::ScalarKind::kF64 ? "f64" : kind == sc::ScalarKind::kF32 ? "f32" : "fixed";
    // The new table in double is the model exactly, up to the stored kind's
    // rounding of f, x0, y0 and the coefficients.
    EXPECT_LT(worst_model, kind == sc::ScalarKind::kF64 ? 1e-6 : 0.01) << name;
    // The runtimes agree with double within the bounds the project holds them to.
    EXPECT_LT(worst_f32, 0.02) << name;  // the float runtime's bound, 0.02″
    EXPECT_LT(worst_fixed, 0.005) << name;  // the fixed-point runtime's, 0.005″
    // The block names the base table.
    const auto block = g::read_recalibration_block(out);
    ASSERT_TRUE(block.has_value()) << name;
    sc::TableHeader h;
    ASSERT_EQ(sc::parse_table_header(base.data(), base.size(), h), sc::TableStatus::kOk);
    EXPECT_EQ(block->base_crc32, h.stored_crc);
    EXPECT_EQ(block->base_bytes, base.size());
    EXPECT_DOUBLE_EQ(block->df_px, 0.8);
    // A recalibration of the recalibrated table replaces the block (one per table).
    const auto again = g::recalibrated_table(out, g::OpticsDelta{0.1, 0, 0, 0}, true);
    EXPECT_EQ(g::check_table(again).status, sc::TableStatus::kOk);
    EXPECT_EQ(again.size(), out.size());
  }
}

TEST(RecalibratedTable, KeepsTheTemperatureBlockAndItsModel) {
  const auto m = starcal::testing::default_thermal_model();
  const auto base = starcal::testing::pack(m, sc::ScalarKind::kF64);
  const auto out = g::recalibrated_table(base, g::OpticsDelta{0.5, 0.0, 0.0, 0.0}, true);
  const auto before = g::read_thermal_block(base), after = g::read_thermal_block(out);
  ASSERT_TRUE(before && after);
  EXPECT_EQ(before->d1, after->d1);
  EXPECT_EQ(before->d2, after->d2);
}

TEST(RecalibratedTable, AnOldDecoderSkipsTheBlockAndADamagedBlockIsRefused) {
  const auto base = starcal::testing::pack(starcal::testing::default_model(), sc::ScalarKind::kF64);
  auto out = g::recalibrated_table(base, g::OpticsDelta{0.5, 0.0, 0.0, 0.0}, true);
  // The block is optional: its must-understand bit is clear.
  sc::TableHeader h;
  ASSERT_EQ(sc::parse_table_header(out.data(), out.size(), h), sc::TableStatus::kOk);
  sc::BlockList list;
  ASSERT_EQ(sc::parse_table_blocks(out.data(), h.geometry.body_end, h.geometry.crc_offset, list), sc::TableStatus::kOk);
  const auto* b = list.find(sc::BlockTag::kRecalibration);
  ASSERT_NE(b, nullptr);
  EXPECT_EQ(b->flags & sc::kBlockMustUnderstand, 0u);
  // A reserved byte set: refused by every runtime.
  out[b->payload_offset + 10] = 1;
  const std::size_t crc_at = out.size() - sc::kCrcSize;
  sc::put_u32(out.data() + crc_at, sc::crc32(out.data(), crc_at));
  EXPECT_EQ(g::check_table(out).as_f64, sc::TableStatus::kReservedNonZero);
}

// ---- the command ----------------------------------------------------------------------

std::string command(const TempDir& d, const std::string& obs, const std::string& extra = "") {
  return "recalibrate " + obs + " --focal-px 3000 --detector 1024x1024 --table-out " + quote(d / "new.bin") +
         " --report " + quote(d / "r.json") + " " + extra;
}

TEST(RecalibrateCli, WritesATableInspectNamesAsARecalibrationAndDocumentsEveryKey) {
  TempDir d("recal-cli");
  SynthOptions o;
  o.truth.df_px = 0.6;
  o.frames = 30;
  write_text(d / "obs.csv", synthesize(o).csv);
  o.seed = 8;  // other frames of the same tracker, scored only
  o.frames = 10;
  write_text(d / "other.csv", synthesize(o).csv);
  auto base = g::nominal_table(kW, kH, kF0, 511.5, 511.5);
  starcal::badinput::write_bytes(d / "base.bin", base);
  const auto r = run_cli("recalibrate " + quote(d / "obs.csv") + " --table " + quote(d / "base.bin") + " --table-out " +
                             quote(d / "new.bin") + " --report " + quote(d / "r.json") + " --plots " + quote(d / "plots") +
                             " --score " + quote(d / "other.csv"),
                         d.path());
  ASSERT_EQ(r.status, 0) << r.all();
  EXPECT_NE(r.errors.find("aberration"), std::string::npos);  // no velocity: said on stderr
  const auto j = nlohmann::json::parse(read_text(d / "r.json"));
  EXPECT_FALSE(j["recalibration"]["aberration_corrected"].get<bool>());
  EXPECT_NEAR(j["recalibration"]["focal_length_px"]["after"].get<double>() - kF0, 0.6, 0.1);
  EXPECT_EQ(j["recalibration"]["scored_files"]["frames_used"].get<int>(), 10);
  EXPECT_LT(j["recalibration"]["scored_files"]["after"]["x_3sigma_arcsec"].get<double>(),
            j["recalibration"]["scored_files"]["before"]["x_3sigma_arcsec"].get<double>());
  const auto insp = run_cli("inspect --json " + quote(d / "new.bin"), d.path());
  ASSERT_EQ(insp.status, 0) << insp.all();
  const auto ij = nlohmann::json::parse(insp.output);
  EXPECT_EQ(ij["recalibration"]["base_table_crc32"], j["base_table"]["crc32"]);
  EXPECT_TRUE(std::filesystem::exists(d / "plots" / "recal-residual-field.svg"));
  EXPECT_TRUE(std::filesystem::exists(d / "plots" / "recal-residual-radius.csv"));
  // Every key of the report is in docs/conventions.md.
  const std::string doc = read_text(std::filesystem::path(STARCAL_SOURCE_DIR) / "docs" / "conventions.md");
  std::vector<std::string> paths;
  starcal::test::key_paths(j, "", paths);
  for (const auto& p : paths) {
    if (p.rfind("recalibration", 0) != 0 && p.rfind("base_table", 0) != 0) continue;
    const bool empty_list = p.size() > 2 && p.compare(p.size() - 2, 2, "[]") == 0;
    EXPECT_NE(doc.find("`" + (empty_list ? p.substr(0, p.size() - 2) : p + "`")), std::string::npos)
        << "docs/conventions.md lacks `" << p << "`";
  }
}

TEST(RecalibrateCli, RefusesTooFewFramesOrStarsAndWritesNothing) {
  TempDir d("recal-few");
  SynthOptions o;
  o.frames = 2;
  write_text(d / "two.csv", synthesize(o).csv);
  auto r = run_cli(command(d, quote(d / "two.csv")), d.path());
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.errors.find("at least 3 frames"), std::string::npos) << r.all();
  o.frames = 4;
  o.stars = 6;  // 24 stars
  write_text(d / "few.csv", synthesize(o).csv);
  r = run_cli(command(d, quote(d / "few.csv")), d.path());
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.errors.find("30 stars"), std::string::npos) << r.all();
  EXPECT_FALSE(std::filesystem::exists(d / "new.bin"));
  EXPECT_FALSE(std::filesystem::exists(d / "r.json"));
}

TEST(RecalibrateCli, SkipsAndCountsAFrameWithFewerThanFourStars) {
  TempDir d("recal-skip");
  SynthOptions o;
  o.frames = 8;
  std::string csv = synthesize(o).csv;
  o.frames = 1;
  o.stars = 3;
  o.seed = 99;
  std::string small = synthesize(o).csv;
  small = small.substr(small.find('\n') + 1);
  for (char& ch : small) {
    if (&ch == &small[0] || (&ch > &small[0] && *(&ch - 1) == '\n')) ch = '9';  // frame 0 -> 9
  }
  write_text(d / "obs.csv", csv + small);
  const auto r = run_cli(command(d, quote(d / "obs.csv")), d.path());
  ASSERT_EQ(r.status, 0) << r.all();
  const auto j = nlohmann::json::parse(read_text(d / "r.json"));
  EXPECT_EQ(j["recalibration"]["rows"]["frames_skipped"].get<int>(), 1);
  EXPECT_EQ(j["recalibration"]["rows"]["in_skipped_frames"].get<int>(), 3);
  EXPECT_EQ(j["recalibration"]["rows"]["frames_used"].get<int>(), 8);
}

TEST(RecalibrateCli, RefusesBadValuesWithFileAndLine) {
  TempDir d("recal-bad");
  const std::string head = "frame,x_px,y_px,ra_deg,dec_deg\n";
  const struct {
    const char* row;
    const char* says;
  } cases[] = {{"0,10,10,nan,5\n", "obs.csv:2: column 'ra_deg'"},
               {"0,10,10,20,95\n", "obs.csv:2: column 'dec_deg': 95 outside"},
               {"0.5,10,10,20,5\n", "obs.csv:2: column 'frame'"},
               {"0,2000,10,20,5\n", "obs.csv:2: centroid (2000, 10) is off the 1024 x 1024 detector"}};
  for (const auto& c : cases) {
    write_text(d / "obs.csv", head + c.row);
    const auto r = run_cli(command(d, quote(d / "obs.csv")), d.path());
    EXPECT_NE(r.status, 0) << c.row;
    EXPECT_NE(r.errors.find(c.says), std::string::npos) << r.all();
  }
  write_text(d / "obs.csv", "frame,x_px,y_px,ra_deg,dec_deg,vx_km_s,vy_km_s,vz_km_s\n0,10,10,20,5,1,2,3000\n");
  EXPECT_NE(run_cli(command(d, quote(d / "obs.csv")), d.path()).errors.find("vz_km_s"), std::string::npos);
  write_text(d / "obs.csv", "frame,x_px,y_px,ra_deg,dec_deg,pmra_mas_yr,pmdec_mas_yr\n0,10,10,20,5,1,2\n");
  const auto pm = run_cli(command(d, quote(d / "obs.csv")), d.path());
  EXPECT_NE(pm.errors.find("obs.csv:2: proper motion needs the epoch"), std::string::npos) << pm.all();
  EXPECT_FALSE(std::filesystem::exists(d / "new.bin"));
}

TEST(RecalibrateCli, RefusesADetectorThatDoesNotMatchTheTableAndAnOutputThatIsAnInput) {
  TempDir d("recal-det");
  SynthOptions o;
  o.frames = 5;
  write_text(d / "obs.csv", synthesize(o).csv);
  starcal::badinput::write_bytes(d / "base.bin", g::nominal_table(kW, kH, kF0, 511.5, 511.5));
  const auto before = read_bytes(d / "base.bin");
  auto r = run_cli("recalibrate " + quote(d / "obs.csv") + " --table " + quote(d / "base.bin") +
                       " --detector 1024x768 --table-out " + quote(d / "new.bin") + " --report " + quote(d / "r.json"),
                   d.path());
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.errors.find("not the 1024 x 768 given"), std::string::npos) << r.all();
  r = run_cli("recalibrate " + quote(d / "obs.csv") + " --table " + quote(d / "base.bin") + " --table-out " +
                  quote(d / "base.bin") + " --report " + quote(d / "r.json"),
              d.path());
  EXPECT_NE(r.status, 0);
  EXPECT_EQ(read_bytes(d / "base.bin"), before);
  r = run_cli("recalibrate " + quote(d / "obs.csv") + " --focal-px 3000 --detector 1024x1024 --table-out " +
                  quote(d / "n.bin") + " --report " + quote(d / "obs.csv"),
              d.path());
  EXPECT_NE(r.status, 0);
  EXPECT_FALSE(std::filesystem::exists(d / "n.bin"));
  EXPECT_EQ(read_text(d / "obs.csv").substr(0, 5), "frame");
}

// ---- real night-sky stars -------------------------------------------------------------

TEST(RecalibrateRealSky, FourPublicImagesGiveAFocalLengthThatHoldsOnHeldOutFrames) {
  g::RecalibrateOptions o;
  o.observations = {std::filesystem::path(STARCAL_SOURCE_DIR) / "tests/ground/data/real-sky/observations.csv"};
  o.focal_px = 5100.0;
  o.detector_width = 1024;
  o.detector_height = 768;
  const auto r = g::recalibrate(o);
  EXPECT_EQ(r.screening.frames.size(), 4u);
  // Every fold's focal length (three images each) within a few px of all four's.
  for (const auto& c : r.holdout.fold_changes) EXPECT_NEAR(c.df_px, r.fit.change.df_px, 5.0);
  // The held-out residual falls several-fold from the nominal start.
  EXPECT_LT(r.holdout.after.x_3sigma_arcsec, 0.5 * r.holdout.before.x_3sigma_arcsec);
  EXPECT_LT(r.holdout.after.y_3sigma_arcsec, 0.5 * r.holdout.before.y_3sigma_arcsec);
  EXPECT_FALSE(r.place.aberration);
}

}  // namespace

namespace {

TEST(RecalibrateCli, RefractionNeedsEachRowsUtcTimeAndIsNotTakenWithVelocities) {
  TempDir d("recal-site");
  write_text(d / "obs.csv", "frame,x_px,y_px,ra_deg,dec_deg,epoch_jyear\n0,10,10,20,5,2026.5\n");
  auto r = run_cli(command(d, quote(d / "obs.csv"), "--site 48.1,11.6,520"), d.path());
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.errors.find("obs.csv:2: refraction (--site) needs each row's time_utc"), std::string::npos) << r.all();
  write_text(d / "obs.csv",
             "frame,x_px,y_px,ra_deg,dec_deg,time_utc,vx_km_s,vy_km_s,vz_km_s\n0,10,10,20,5,2026-06-01T22:00:00Z,1,2,3\n");
  r = run_cli(command(d, quote(d / "obs.csv"), "--site 48.1,11.6,520"), d.path());
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.errors.find("give --site or the velocity columns, not both"), std::string::npos) << r.all();
  write_text(d / "obs.csv", "frame,x_px,y_px,ra_deg,dec_deg,time_utc\n0,10,10,20,5,2026-06-01 22:00\n");
  r = run_cli(command(d, quote(d / "obs.csv")), d.path());
  EXPECT_NE(r.errors.find("obs.csv:2: column 'time_utc'"), std::string::npos) << r.all();
  EXPECT_FALSE(std::filesystem::exists(d / "new.bin"));
}

}  // namespace
