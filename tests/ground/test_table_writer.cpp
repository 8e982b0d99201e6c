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

#include "paper_fixture.hpp"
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
    EXPECT_EQ(line, "x_px,y_px,vx,vy,vz,status");
    int rows = 0;
    std::vector<unsigned> statuses;
    while (std::getline(oin, line)) {
      ++rows;
      statuses.push_back(static_cast<unsigned>(std::stoul(line.substr(line.rfind(',') + 1))));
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
