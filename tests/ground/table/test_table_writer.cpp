// pack_table() and the flight runtime against the ground's own evaluation:
// the runtime in double reproduces zone_correction() to 1e-9 px over the
// whole detector (same cell, same extrapolation flag); every kind packs and
// loads; unrepresentable models are refused with a reason; and the table
// commands (inspect, export-c, apply) work end to end.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <memory>
#include <random>
#include <sstream>
#include <stdexcept>
#include <string>
#include <unistd.h>

#include "support/paper_fixture.hpp"
#include "starcal/common/table_header.hpp"
#include "starcal/flight/fixed_convert.hpp"
#include "starcal/flight/runtime.hpp"
#include "starcal/ground/io/atomic_file.hpp"
#include "starcal/ground/table/table_report.hpp"
#include "starcal/ground/table/table_writer.hpp"
#include "starcal/ground/models/zone_model.hpp"

namespace fs = std::filesystem;
namespace sf = starcal::flight;
namespace sc = starcal::common;
namespace sg = starcal::ground;

namespace {

constexpr std::size_t kCap = 32;

const sg::CalibrationModel& model() { return starcal::test::paper_case().fit.model; }

template <typename Scalar>
std::unique_ptr<sf::CoefficientTable<Scalar, kCap, kCap>> decode(const std::vector<std::uint8_t>& b) {
  auto t = std::make_unique<sf::CoefficientTable<Scalar, kCap, kCap>>();
  EXPECT_EQ(sf::decode_table(b.data(), b.size(), *t), sc::TableStatus::kOk);
  return t;
}

fs::path temp_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("starcal-table-" + name + "-" + std::to_string(::getpid()));
  fs::create_directories(d);
  return d;
}

int run(const std::string& args, std::string* out = nullptr) {
  const fs::path log = fs::temp_directory_path() / ("starcal-table-cli-" + std::to_string(::getpid()) + ".log");
  const std::string cmd = std::string(STARCAL_CLI) + " " + args + " > " + log.string() + " 2>&1";
  const int rc = std::system(cmd.c_str());
  if (out != nullptr) {
    std::ifstream in(log);
    std::stringstream ss;
    ss << in.rdbuf();
    *out = ss.str();
  }
  return rc;
}

}  // namespace

TEST(TableWriter, DoubleRuntimeReproducesZoneCorrectionOverTheDetector) {
  const auto& m = model();
  const auto bytes = sg::pack_table(m, sc::ScalarKind::kF64);
  const auto t = decode<double>(bytes);
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> ux(-0.5, m.detector_width_px - 0.5), uy(-0.5, m.detector_height_px - 0.5);
  double worst = 0.0;
  int extrapolated = 0;
  constexpr int kGrid = 400;
  for (int k = 0; k < kGrid * kGrid + 100000; ++k) {
    double x = 0, y = 0;
    if (k < kGrid * kGrid) {
      x = -0.5 + m.detector_width_px * ((k % kGrid) + 0.5) / kGrid;
      y = -0.5 + m.detector_height_px * ((k / kGrid) + 0.5) / kGrid;
    } else {
      x = ux(rng);
      y = uy(rng);
    }
    const sg::ZoneCorrection z = sg::zone_correction(m, x, y);
    const auto r = sf::correct_star(*t, x, y);
    const double e = std::max(std::fabs(r.x_px - (x + z.dx)), std::fabs(r.y_px - (y + z.dy)));
    worst = std::max(worst, e);
    ASSERT_LE(e, 1e-9) << "at (" << x << ", " << y << ") cell " << z.cell_i << "," << z.cell_j;
    ASSERT_EQ((r.status & sc::kStarExtrapolated) != 0, z.extrapolated) << x << ", " << y;
    ASSERT_EQ((r.status & sc::kStarFlaggedCell) != 0, z.cell_flags != 0) << x << ", " << y;
    extrapolated += z.extrapolated ? 1 : 0;
  }
  EXPECT_GT(extrapolated, 0);  // the rim was exercised
  std::printf("  max |flight double - zone_correction| = %.3g px\n", worst);
}

TEST(TableWriter, EveryKindPacksAndLoadsInEveryRuntime) {
  for (auto kind : {sc::ScalarKind::kF64, sc::ScalarKind::kF32, sc::ScalarKind::kFixed}) {
    const auto bytes = sg::pack_table(model(), kind);
    sc::TableHeader h;
    ASSERT_EQ(sc::parse_table_header(bytes.data(), bytes.size(), h), sc::TableStatus::kOk);
    EXPECT_EQ(h.kind, static_cast<std::uint8_t>(kind));
    EXPECT_EQ(h.nx, model().mesh.nx);
    (void)decode<double>(bytes);
    (void)decode<float>(bytes);
    (void)decode<sf::FixedPx>(bytes);
    const auto check = sg::check_table(bytes);
    EXPECT_EQ(check.status, sc::TableStatus::kOk);
  }
}

TEST(TableWriter, FixedAndFloatTablesStayCloseToDouble) {
  const auto td = decode<double>(sg::pack_table(model(), sc::ScalarKind::kF64));
  const auto tf = decode<float>(sg::pack_table(model(), sc::ScalarKind::kF32));
  const auto tq = decode<sf::FixedPx>(sg::pack_table(model(), sc::ScalarKind::kFixed));
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-0.5, 1023.5);
  double wf = 0, wq = 0;
  for (int k = 0; k < 200000; ++k) {
    const double x = u(rng), y = u(rng);
    const auto d = sf::correct_star(*td, x, y);
    const auto f = sf::correct_star(*tf, static_cast<float>(x), static_cast<float>(y));
    const auto q = sf::correct_star(*tq, sf::fixed_from_double<16>(x), sf::fixed_from_double<16>(y));
    auto ang = [](double ax, double ay, double az, double bx, double by, double bz) {
      const double cx = ay * bz - az * by, cy = az * bx - ax * bz, cz = ax * by - ay * bx;
      return std::atan2(std::sqrt(cx * cx + cy * cy + cz * cz), ax * bx + ay * by + az * bz) * 206264.80624709636;
    };
    wf = std::max(wf, ang(d.v.x, d.v.y, d.v.z, f.v.x, f.v.y, f.v.z));
    wq = std::max(wq, ang(d.v.x, d.v.y, d.v.z, sf::to_double(q.v.x), sf::to_double(q.v.y), sf::to_double(q.v.z)));
  }
  std::printf("  fitted paper model: max angle vs double: f32 table %.5f\", fixed table %.5f\"\n", wf, wq);
  EXPECT_LE(wf, 0.02);
  EXPECT_LE(wq, 0.005);
}

// Valid campaigns pack in every scalar. The lookup check used to compare the
// f32 / fixed table (rounded nodes) with the fitter's unrounded mesh, so a
// sample point within rounding of an edge refused the campaign ("bounded
// cell lookup lands outside its cell"). Seeds, lattice sizes, lattice
// offsets on the detector (pointing and principal point) and roll
// misalignments; few frames per node, so that the fits are cheap.
TEST(TableWriter, SimulatedCampaignsPackInEveryScalar) {
  constexpr int kCampaigns = 16;
  int packed = 0;
  for (int n = 0; n < kCampaigns; ++n) {
    sg::SensorModel sensor = sg::preset_sensor("paper");
    sg::SimulationConfig cfg = sg::preset_config("paper");
    cfg.seed = 1000u + static_cast<std::uint64_t>(n);
    cfg.frames = 2;
    cfg.validation_points = 10;  // a validation set: no leave-one-node-out refits
    cfg.lattice = 8 + n % 5;
    cfg.half_field_deg = 8.0 + 0.1 * (n % 7);
    sensor.alignment = {0.004 * (n % 3 - 1), 0.003 * ((n / 3) % 3 - 1), 0.02 * (n % 4)};
    sensor.intrinsics.x0_px += 1.7 * (n % 5);
    sensor.intrinsics.y0_px -= 2.3 * (n % 4);
    const auto sim = sg::simulate(sensor, cfg);
    std::vector<sg::TurntablePoint> val;
    for (const auto& r : sim.validation) val.push_back({r.azimuth_deg, r.elevation_deg, r.x_px, r.y_px, 1, 0});
    sg::FitOptions options;
    options.methods = {"zone"};  // the model the table packs, alone
    const auto fit = sg::fit_calibration(starcal::test::campaign_from(sim), &val, options);
    for (auto kind : {sc::ScalarKind::kF64, sc::ScalarKind::kF32, sc::ScalarKind::kFixed}) {
      try {
        const auto bytes = sg::pack_table(fit.model, kind);
        (void)decode<double>(bytes);
        (void)decode<float>(bytes);
        (void)decode<sf::FixedPx>(bytes);
        ++packed;
      } catch (const std::exception& e) {
        ADD_FAILURE() << "campaign " << n << " (lattice " << cfg.lattice << ", seed " << cfg.seed << "), kind "
                      << static_cast<int>(kind) << ": " << e.what();
      }
    }
  }
  EXPECT_EQ(packed, 3 * kCampaigns);
}

// The same at its root, deterministically: a node column moved so that one of
// the writer's lookup sample points lies within float / Q16 rounding of a
// mesh edge, on either side. Whichever cell the rounded table gives it, the
// table is a valid one and packs.
TEST(TableWriter, SamplePointsWithinRoundingOfAnEdgePackInEveryScalar) {
  const sg::CalibrationModel& base = model();
  const int nx = base.mesh.nx;
  const int i = nx / 2, j = base.mesh.ny / 2;
  const std::size_t lo = static_cast<std::size_t>(j * nx + i), hi = lo + static_cast<std::size_t>(nx);
  // The writer samples x = -0.5 + W (a + 0.37) / 161, y likewise with 0.61.
  const double y0 = base.mesh.node_y[lo], y1 = base.mesh.node_y[hi];
  const int b = static_cast<int>(std::ceil(((y0 + y1) / 2 + 0.5) * 161.0 / base.detector_height_px - 0.61));
  const double ys = -0.5 + base.detector_height_px * (b + 0.61) / 161.0;
  const double xe = base.mesh.node_x[lo] + (base.mesh.node_x[hi] - base.mesh.node_x[lo]) * (ys - y0) / (y1 - y0);
  const int a = static_cast<int>(std::lround((xe + 0.5) * 161.0 / base.detector_width_px - 0.37));
  const double xs = -0.5 + base.detector_width_px * (a + 0.37) / 161.0;
  int packed = 0, tried = 0;
  for (double eps : {-2e-5, -1e-5, -5e-6, -2e-6, -1e-6, 0.0, 1e-6, 2e-6, 5e-6, 1e-5, 2e-5}) {
    sg::CalibrationModel m = base;
    const double shift = xs + eps - xe;  // the edge passes eps px right of the sample point
    m.mesh.node_x[lo] += shift;
    m.mesh.node_x[hi] += shift;
    for (auto kind : {sc::ScalarKind::kF64, sc::ScalarKind::kF32, sc::ScalarKind::kFixed}) {
      ++tried;
      try {
        (void)sg::pack_table(m, kind);
        ++packed;
      } catch (const std::exception& e) {
        ADD_FAILURE() << "edge " << eps << " px from (" << xs << ", " << ys << "), kind " << static_cast<int>(kind)
                      << ": " << e.what();
      }
    }
  }
  EXPECT_EQ(packed, tried);
}

// The decoder's correction cap (flight/table_plausibility.hpp) leaves a wide
// margin for what the fitter writes: the bound on every preset's table is
// below half the cap (the 30° lens uses the most).
TEST(TableWriter, PresetTablesUseLittleOfTheCorrectionCap) {
  for (const std::string& preset : sg::preset_names()) {
    sg::SimulationConfig cfg = sg::preset_config(preset);
    cfg.frames = 2;
    cfg.validation_points = 10;
    const auto sim = sg::simulate(sg::preset_sensor(preset), cfg);
    std::vector<sg::TurntablePoint> val;
    for (const auto& r : sim.validation) val.push_back({r.azimuth_deg, r.elevation_deg, r.x_px, r.y_px, 1, 0});
    sg::FitOptions options;
    options.methods = {"zone"};
    const auto fit = sg::fit_calibration(starcal::test::campaign_from(sim), &val, options);
    const auto bytes = sg::pack_table(fit.model, sc::ScalarKind::kF64);
    sc::TableHeader h;
    ASSERT_EQ(sc::parse_table_header(bytes.data(), bytes.size(), h), sc::TableStatus::kOk);
    const sf::detail::plausibility::StoredTable v{bytes.data(), &h};
    std::int64_t bx = 0, by = 0;
    ASSERT_EQ(sf::detail::plausibility::correction_bound(v, bx, by), sc::TableStatus::kOk) << preset;
    const double bound = std::ldexp(static_cast<double>(std::max(bx, by)), -20);
    const double cap = std::max(h.detector_width, h.detector_height) / static_cast<double>(sf::detail::premise::kCorrectionLensDivisor);
    std::printf("  preset %-10s correction bound %6.2f px of the %.0f-px cap\n", preset.c_str(), bound, cap);
    EXPECT_LT(bound, cap / 2) << preset;
  }
}

TEST(TableWriter, RefusesUnrepresentableModels) {
  auto expect_refused = [](sg::CalibrationModel m, sc::ScalarKind kind, const char* what) {
    try {
      (void)sg::pack_table(m, kind);
      ADD_FAILURE() << what << ": accepted";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).size(), 0u) << what;
    }
  };
  {
    auto m = model();
    m.mesh.nx = 1;
    expect_refused(m, sc::ScalarKind::kF64, "nx = 1");
  }
  {
    auto m = model();
    m.mesh.node_x.pop_back();
    expect_refused(m, sc::ScalarKind::kF64, "short node array");
  }
  {
    auto m = model();
    m.polynomial.rx[2] = std::numeric_limits<double>::quiet_NaN();
    expect_refused(m, sc::ScalarKind::kF32, "NaN coefficient");
  }
  {
    auto m = model();
    m.mesh.gx[5][1] = 1e7;
    expect_refused(m, sc::ScalarKind::kFixed, "huge cell coefficient");
    expect_refused(m, sc::ScalarKind::kF64, "huge cell coefficient");
  }
  {
    auto m = model();
    m.detector_width_px = 100000;
    expect_refused(m, sc::ScalarKind::kF64, "detector too wide for the format");
  }
  {
    auto m = model();
    std::swap(m.mesh.node_x[12], m.mesh.node_x[13]);
    expect_refused(m, sc::ScalarKind::kF64, "folded mesh");
  }
}

// A mesh with a folded cell, disabled as the fitter disables it: inspect
// says that the runtimes locate its stars with the exact lookup.
TEST(TableCommands, InspectSaysWhenTheMeshNeedsTheExactLookup) {
  auto m = model();
  auto& z = m.mesh;
  const int nx = z.nx, c = 5 * nx + 3, a = 4 * nx + 3;  // node (3, 5) moved below node (3, 4)
  z.node_x[static_cast<std::size_t>(c)] = z.node_x[static_cast<std::size_t>(a)] + 0.4;
  z.node_y[static_cast<std::size_t>(c)] = z.node_y[static_cast<std::size_t>(a)] - 0.36;
  for (int j = 0; j + 1 < z.ny; ++j) {
    for (int i = 0; i + 1 < nx; ++i) {
      const int p = j * nx + i, ring[4] = {p, p + 1, p + nx + 1, p + nx};
      bool convex = true;
      for (int k = 0; k < 4; ++k) {
        auto at = [&](int n, const std::vector<double>& v) { return v[static_cast<std::size_t>(ring[n % 4])]; };
        const double ux = at(k + 1, z.node_x) - at(k, z.node_x), uy = at(k + 1, z.node_y) - at(k, z.node_y);
        const double vx = at(k + 2, z.node_x) - at(k + 1, z.node_x), vy = at(k + 2, z.node_y) - at(k + 1, z.node_y);
        convex = convex && ux * vy - uy * vx > 0.0;
      }
      if (!convex) z.cell_flags[static_cast<std::size_t>(j * (nx - 1) + i)] |= sc::kCellDisabled;
    }
  }
  const auto bytes = sg::pack_table(m, sc::ScalarKind::kF64);
  const std::string out = sg::describe_table(bytes, sg::check_table(bytes));
  EXPECT_NE(out.find("verdict              ok"), std::string::npos) << out;
  EXPECT_NE(out.find("cell lookup          exact, in integers"), std::string::npos) << out;
}

TEST(TableCommands, InspectExportApply) {
  const fs::path d = temp_dir("cmd");
  for (const char* kind : {"f64", "f32", "fixed"}) {
    const auto bytes = sg::pack_table(model(), *sg::parse_scalar_kind(kind));
    const fs::path table = d / (std::string("t_") + kind + ".bin");
    sg::write_file_atomically(table, std::span<const std::uint8_t>(bytes));
    std::string out;
    ASSERT_EQ(run("inspect " + table.string(), &out), 0) << out;
    EXPECT_NE(out.find("verdict              ok"), std::string::npos) << out;
    EXPECT_NE(out.find(std::string("scalar kind          ") + kind), std::string::npos) << out;
    EXPECT_NE(out.find("cell lookup          lookup grid"), std::string::npos) << out;
    // The smallest store that holds it (the paper table: 10 x 10 nodes).
    EXPECT_NE(out.find("store capacity       at least 10 x 10 nodes (C++ TableStore<Scalar, 10, 10>; C "
                       "STARCAL_C_CAPACITY=10 or more)"),
              std::string::npos)
        << out;
    // export-c: a header with the bytes; the symbol is validated.
    const fs::path h = d / (std::string("t_") + kind + ".h");
    ASSERT_EQ(run("export-c " + table.string() + " --out " + h.string() + " --symbol starcal_table_" + kind, &out), 0)
        << out;
    std::ifstream hin(h);
    std::stringstream hs;
    hs << hin.rdbuf();
    EXPECT_NE(hs.str().find("const uint8_t starcal_table_" + std::string(kind) + "["), std::string::npos);
    EXPECT_NE(hs.str().find("#define starcal_table_" + std::string(kind) + "_LEN " + std::to_string(bytes.size())),
              std::string::npos);
    // The capacity macros, and C89 comments only.
    const std::string sym = "starcal_table_" + std::string(kind);
    EXPECT_NE(hs.str().find("#define " + sym + "_NX 10u"), std::string::npos) << hs.str().substr(0, 2000);
    EXPECT_NE(hs.str().find("#define " + sym + "_NY 10u"), std::string::npos);
    EXPECT_NE(hs.str().find("#define " + sym + "_KIND " + std::to_string(int(*sg::parse_scalar_kind(kind)))),
              std::string::npos);
    EXPECT_NE(hs.str().find("#define " + sym + "_REQUIRE_CAPACITY(max_nx, max_ny)"), std::string::npos);
    EXPECT_EQ(hs.str().find("//"), std::string::npos);
    EXPECT_NE(run("export-c " + table.string() + " --out " + (d / "bad.h").string() + " --symbol 9bad"), 0);
    EXPECT_NE(run("export-c " + table.string() + " --out " + (d / "bad.h").string() + " --symbol int"), 0);
    EXPECT_FALSE(fs::exists(d / "bad.h"));
    // apply: one row per input row, same order, through the flight runtime.
    const fs::path in = d / "in.csv";
    sg::write_file_atomically(in, std::string_view("# centroids\nx_px,y_px\n512,512\n100.25,900.5\n-3,5\n1023.4,0\n"));
    const fs::path o = d / (std::string("o_") + kind + ".csv");
    ASSERT_EQ(run("apply --table " + table.string() + " " + in.string() + " --out " + o.string(), &out), 0) << out;
    std::ifstream oin(o);
    std::string line;
    std::getline(oin, line);
    EXPECT_EQ(line, "x_px,y_px,xc_px,yc_px,vx,vy,vz,status,status_names");
    int rows = 0;
    std::vector<unsigned> statuses;
    while (std::getline(oin, line)) {
      ++rows;
      std::vector<std::string> f;
      std::stringstream ls(line);
      for (std::string s; std::getline(ls, s, ',');) f.push_back(s);
      ASSERT_EQ(f.size(), 9u) << line;
      statuses.push_back(static_cast<unsigned>(std::stoul(f[7])));
    }
    EXPECT_EQ(rows, 4);
    ASSERT_EQ(statuses.size(), 4u);
    EXPECT_EQ(statuses[0], 0u);
    EXPECT_NE(statuses[2] & sc::kStarOffDetector, 0u);
  }
  // A corrupted table: inspect and apply fail with the status name, nothing written.
  auto bytes = sg::pack_table(model(), sc::ScalarKind::kF64);
  bytes[100] ^= 0x40;
  const fs::path bad = d / "bad.bin";
  sg::write_file_atomically(bad, std::span<const std::uint8_t>(bytes));
  std::string out;
  EXPECT_NE(run("inspect " + bad.string(), &out), 0);
  EXPECT_NE(out.find("bad_crc"), std::string::npos) << out;
  EXPECT_NE(run("apply --table " + bad.string() + " " + (d / "in.csv").string() + " --out " + (d / "x.csv").string(),
                &out),
            0);
  EXPECT_NE(out.find("bad_crc"), std::string::npos) << out;
  EXPECT_FALSE(fs::exists(d / "x.csv"));
  fs::remove_all(d);
}

// A model with a pixel-phase correction packs as format version 2 with an
// S-curve block (the runtime applies it first), whose version-1 body is the
// table the model packs to without it; inspect shows the block.
TEST(TableWriter, ScurveModelPacksAsVersionTwoAndInspectShowsIt) {
  auto m = model();
  ASSERT_FALSE(m.scurve.has_value());
  sc::ScurveModel s;
  s.bins = 10;
  s.centre_x_px = m.intrinsics.x0_px;
  s.centre_y_px = m.intrinsics.y0_px;
  s.inv_radius2 = 4.0 / (m.detector_width_px * m.detector_width_px + m.detector_height_px * m.detector_height_px);
  for (int k = 0; k < s.bins; ++k) {
    const double shape = -std::sin(2.0 * M_PI * k / s.bins);
    s.x_base[static_cast<std::size_t>(k)] = 0.05 * shape;
    s.x_slope[static_cast<std::size_t>(k)] = 0.02 * shape;
    s.y_base[static_cast<std::size_t>(k)] = 0.03 * shape;
  }
  m.scurve = s;
  const fs::path d = temp_dir("scurve");
  for (auto kind : {sc::ScalarKind::kF64, sc::ScalarKind::kF32, sc::ScalarKind::kFixed}) {
    const auto plain = sg::pack_table(model(), kind);
    const auto bytes = sg::pack_table(m, kind);
    EXPECT_EQ(sc::get_u16(plain.data() + sc::hdr::kVersion), sc::kFormatVersionPlain);
    EXPECT_EQ(sc::get_u16(bytes.data() + sc::hdr::kVersion), sc::kFormatVersionBlocks);
    ASSERT_GT(bytes.size(), plain.size());
    EXPECT_TRUE(std::equal(plain.begin() + 12, plain.end() - 4, bytes.begin() + 12));
    auto t = decode<double>(bytes);
    EXPECT_EQ(t->scurve.bins, 10);
    const fs::path table = d / "t.bin";
    sg::write_file_atomically(table, std::span<const std::uint8_t>(bytes));
    std::string out;
    ASSERT_EQ(run("inspect " + table.string(), &out), 0) << out;
    EXPECT_NE(out.find("(S-curve)"), std::string::npos) << out;
    EXPECT_NE(out.find("S-curve amplitude  x 0.0476 px on axis"), std::string::npos) << out;
    EXPECT_NE(out.find("verdict              ok"), std::string::npos) << out;
  }
  m.scurve->bins = 2;
  EXPECT_THROW(sg::pack_table(m, sc::ScalarKind::kF64), std::invalid_argument);
}
