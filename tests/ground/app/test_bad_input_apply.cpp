// Bad-input matrix of `starcal apply`, `starcal inspect` and `starcal
// export-c`, one test per case, through the real CLI. The table is
// the fit of a small simulated campaign (support/cli_contract.hpp), or one
// crafted with the common/ encoder (support/synthetic_table.hpp)
// when a case needs a table the fitter would never write.
#include <cmath>

#include "support/synthetic_table.hpp"
#include "support/cli_contract.hpp"
#include "starcal/common/table_encoder.hpp"
#include "starcal/common/thermal_model.hpp"

namespace {

using namespace starcal::badinput;
using starcal::common::ScalarKind;
namespace st = starcal::testing;

std::string centroids_csv(const std::string& eol = "\n") {
  std::string s = "x_px,y_px" + eol;
  for (int k = 0; k < 30; ++k) {
    s += std::to_string(20.0 + 33.1 * k) + "," + std::to_string(1000.0 - 31.7 * k) + eol;
  }
  return s;
}

struct OutRow {
  double x = 0, y = 0, vx = 0, vy = 0, vz = 0;
  int status = -1;
  std::string xc, yc, status_names;  ///< as written
};

// The output's columns by name (the input's columns come first, in their order).
std::vector<OutRow> parse_output(const std::string& text, std::string* header = nullptr) {
  std::vector<OutRow> rows;
  std::vector<std::string> names;
  auto at = [&](const std::vector<std::string>& f, const char* name) -> std::string {
    for (std::size_t c = 0; c < names.size() && c < f.size(); ++c) {
      if (names[c] == name) return f[c];
    }
    return "";
  };
  for (const auto& l : lines_of(text)) {
    if (l.empty() || l[0] == '#') continue;
    if (names.empty()) {
      if (header) *header = l;
      names = split(l);
      continue;
    }
    const auto f = split(l);
    if (f.size() != names.size()) {
      rows.push_back({});
      continue;
    }
    rows.push_back({std::stod(at(f, "x_px")), std::stod(at(f, "y_px")), std::stod(at(f, "vx")), std::stod(at(f, "vy")),
                    std::stod(at(f, "vz")), std::stoi(at(f, "status")), at(f, "xc_px"), at(f, "yc_px"),
                    at(f, "status_names")});
  }
  return rows;
}

// The stars of two outputs agree (every added column, written alike).
void expect_same_stars(const std::string& a, const std::string& b) {
  const auto ra = parse_output(a), rb = parse_output(b);
  ASSERT_EQ(ra.size(), rb.size());
  for (std::size_t k = 0; k < ra.size(); ++k) {
    EXPECT_EQ(ra[k].x, rb[k].x) << k;
    EXPECT_EQ(ra[k].y, rb[k].y) << k;
    EXPECT_EQ(ra[k].xc, rb[k].xc) << k;
    EXPECT_EQ(ra[k].yc, rb[k].yc) << k;
    EXPECT_EQ(ra[k].vx, rb[k].vx) << k;
    EXPECT_EQ(ra[k].vy, rb[k].vy) << k;
    EXPECT_EQ(ra[k].vz, rb[k].vz) << k;
    EXPECT_EQ(ra[k].status, rb[k].status) << k;
    EXPECT_EQ(ra[k].status_names, rb[k].status_names) << k;
  }
}

class ApplyBadInput : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_TRUE(fit_baseline().ok) << fit_baseline().why;
    fs::create_directories(out_dir());
    table_ = in_dir() / "table.bin";
    write_bytes(table_, fit_baseline().table);
    plain_ = write("centroids.csv", centroids_csv());
  }
  fs::path in_dir() const { return tmp_.path(); }
  fs::path out_dir() const { return tmp_.path() / "out"; }
  fs::path write(const std::string& name, const std::string& text) {
    const fs::path p = in_dir() / name;
    write_text(p, text);
    return p;
  }
  fs::path write_table(const std::string& name, const std::vector<std::uint8_t>& bytes) {
    const fs::path p = in_dir() / name;
    write_bytes(p, bytes);
    return p;
  }
  RunResult apply(const fs::path& input, const fs::path& table, const std::string& extra = "") {
    return run_cli("apply --table " + quote(table) + " " + quote(input) + " --out " + quote(out_dir() / "o.csv") +
                       (extra.empty() ? "" : " " + extra),
                   in_dir());
  }
  RunResult apply(const fs::path& input) { return apply(input, table_); }
  std::string plain_output() {
    static std::string cached;
    if (cached.empty()) {
      TempDir d("badinput-apply-plain");
      const RunResult r = run_cli("apply --table " + quote(table_) + " " + quote(plain_) + " --out " +
                                      quote(d / "o.csv"),
                                  d.path());
      EXPECT_EQ(r.status, 0) << r.all();
      cached = read_text(d / "o.csv");
    }
    return cached;
  }
  void expect_same_output(const RunResult& r) {
    ASSERT_EQ(r.status, 0) << r.all();
    EXPECT_EQ(read_text(out_dir() / "o.csv"), plain_output());
    EXPECT_EQ(entries(out_dir()).size(), 1u) << joined(entries(out_dir()));
  }
  // Other columns or another order: the input's columns are kept as they
  // are, the stars are the same.
  void expect_same_stars_as_plain(const RunResult& r, const std::string& header) {
    ASSERT_EQ(r.status, 0) << r.all();
    std::string h;
    parse_output(read_text(out_dir() / "o.csv"), &h);
    EXPECT_EQ(h, header + ",xc_px,yc_px,vx,vy,vz,status,status_names");
    expect_same_stars(read_text(out_dir() / "o.csv"), plain_output());
    EXPECT_EQ(entries(out_dir()).size(), 1u) << joined(entries(out_dir()));
  }
  TempDir tmp_{"badinput-apply"};
  fs::path table_, plain_;
};

// --- the centroid file --------------------------------------------------------

TEST_F(ApplyBadInput, PlainFileGivesOneRowPerStarInOrder) {
  const RunResult r = apply(plain_);
  ASSERT_EQ(r.status, 0) << r.all();
  std::string header;
  const auto rows = parse_output(read_text(out_dir() / "o.csv"), &header);
  EXPECT_EQ(header, "x_px,y_px,xc_px,yc_px,vx,vy,vz,status,status_names");
  ASSERT_EQ(rows.size(), 30u);
  for (const auto& o : rows) {
    EXPECT_NEAR(std::sqrt(o.vx * o.vx + o.vy * o.vy + o.vz * o.vz), 1.0, 1e-6);
    EXPECT_GE(o.status, 0);
  }
}

TEST_F(ApplyBadInput, EmptyFileIsRefused) {
  const auto p = write("empty.csv", "");
  expect_refused(apply(p), p, 1, {{"empty", "no header"}}, out_dir());
}

TEST_F(ApplyBadInput, HeaderOnlyIsRefusedOrGivesAnEmptyTable) {
  const auto p = write("header.csv", "x_px,y_px\n");
  const RunResult r = apply(p);
  if (r.status == 0) {
    std::string header;
    EXPECT_TRUE(parse_output(read_text(out_dir() / "o.csv"), &header).empty());
    EXPECT_EQ(header, "x_px,y_px,xc_px,yc_px,vx,vy,vz,status,status_names");
  } else {
    expect_refused(r, p, 1, {{"no data", "no rows"}}, out_dir());
  }
}

TEST_F(ApplyBadInput, UnknownColumnNamesAreRefused) {
  const auto p = write("unknown.csv", "x,y\n1,2\n");
  expect_refused(apply(p), p, 1, {{"x_px"}}, out_dir());
}

TEST_F(ApplyBadInput, MissingColumnIsRefused) {
  const auto p = write("missing.csv", "x_px,flux\n1,2\n");
  expect_refused(apply(p), p, 1, {{"y_px"}}, out_dir());
}

TEST_F(ApplyBadInput, DuplicatedColumnIsRefused) {
  const auto p = write("dup.csv", "x_px,y_px,y_px\n1,2,3\n");
  expect_refused(apply(p), p, 1, {{"y_px"}, {"more than once", "duplicate"}}, out_dir());
}

TEST_F(ApplyBadInput, ReorderedColumnsGiveTheSameOutput) {
  std::string s = "y_px,x_px\n";
  for (const auto& l : lines_of(centroids_csv())) {
    if (l == "x_px,y_px") continue;
    const auto f = split(l);
    s += f[1] + "," + f[0] + "\n";
  }
  expect_same_stars_as_plain(apply(write("reordered.csv", s)), "y_px,x_px");
}

TEST_F(ApplyBadInput, ExtraColumnsGiveTheSameOutput) {
  std::string s = "id,x_px,flux,y_px\n";
  int k = 0;
  for (const auto& l : lines_of(centroids_csv())) {
    if (l == "x_px,y_px") continue;
    const auto f = split(l);
    s += std::to_string(k++) + "," + f[0] + ",1234.5," + f[1] + "\n";
  }
  expect_same_stars_as_plain(apply(write("extra.csv", s)), "id,x_px,flux,y_px");
}

TEST_F(ApplyBadInput, CrlfLineEndsGiveTheSameOutput) {
  expect_same_output(apply(write("crlf.csv", centroids_csv("\r\n"))));
}

TEST_F(ApplyBadInput, Utf8BomGivesTheSameOutput) {
  expect_same_output(apply(write("bom.csv", "\xEF\xBB\xBF" + centroids_csv())));
}

TEST_F(ApplyBadInput, NonNumericFieldIsRefused) {
  const auto p = write("text.csv", "x_px,y_px\n1,2\n3,4\nfive,6\n");
  expect_refused(apply(p), p, 4, {{"x_px"}, {"not a number"}}, out_dir());
}

// Non-finite centroids: either the whole file is refused at that line, or the
// star gets the non-finite status bit (8) and the zero vector; never garbage.
void expect_non_finite_handled(const RunResult& r, const fs::path& p, int line, const fs::path& out_dir,
                               std::size_t row) {
  if (r.status != 0) {
    expect_refused(r, p, line, {{"finite", "nan", "inf"}}, out_dir);
    return;
  }
  const auto rows = parse_output(read_text(out_dir / "o.csv"));
  ASSERT_GT(rows.size(), row);
  EXPECT_NE(rows[row].status & 8, 0) << "non-finite centroid without the non-finite status";
  EXPECT_EQ(rows[row].vx, 0.0);
  EXPECT_EQ(rows[row].vy, 0.0);
  EXPECT_EQ(rows[row].vz, 0.0);
}

TEST_F(ApplyBadInput, NaNIsRefusedOrFlagged) {
  const auto p = write("nan.csv", "x_px,y_px\n1,2\nnan,6\n");
  expect_non_finite_handled(apply(p), p, 3, out_dir(), 1);
}

TEST_F(ApplyBadInput, InfinityIsRefusedOrFlagged) {
  const auto p = write("inf.csv", "x_px,y_px\n1,2\n3,-inf\n");
  expect_non_finite_handled(apply(p), p, 3, out_dir(), 1);
}

TEST_F(ApplyBadInput, AbsurdMagnitudesAreFlaggedOffDetectorWithFiniteVectors) {
  const auto p = write("absurd.csv", "x_px,y_px\n1e30,500\n500,-1e300\n-4e9,7e12\n1.7e308,1.7e308\n");
  const RunResult r = apply(p);
  ASSERT_EQ(r.status, 0) << r.all();
  const auto rows = parse_output(read_text(out_dir() / "o.csv"));
  ASSERT_EQ(rows.size(), 4u);
  for (const auto& o : rows) {
    EXPECT_NE(o.status & 4, 0) << "off-detector centroid without the off-detector status";
    EXPECT_TRUE(std::isfinite(o.vx) && std::isfinite(o.vy) && std::isfinite(o.vz));
    EXPECT_NEAR(std::sqrt(o.vx * o.vx + o.vy * o.vy + o.vz * o.vz), 1.0, 1e-6);
  }
}

// The same beyond float's range in every runtime scalar: f32 takes the
// centroid saturated (the plain double-to-float conversion is undefined and
// reported such stars as non-finite), so every scalar says off the detector.
TEST_F(ApplyBadInput, AbsurdMagnitudesAreOffDetectorInEveryScalar) {
  const auto p = write("absurd.csv", "x_px,y_px\n-1e300,500\n500,1e300\n1e39,-1e39\n-1.7e308,1.7e308\n");
  for (const char* scalar : {"f64", "f32", "fixed"}) {
    const RunResult r = apply(p, table_, std::string("--scalar ") + scalar);
    ASSERT_EQ(r.status, 0) << scalar << ": " << r.all();
    const auto rows = parse_output(read_text(out_dir() / "o.csv"));
    ASSERT_EQ(rows.size(), 4u) << scalar;
    for (std::size_t k = 0; k < rows.size(); ++k) {
      const auto& o = rows[k];
      EXPECT_EQ(o.status & 12, 4) << scalar << " star " << k << ": off the detector, and finite";
      EXPECT_NEAR(std::sqrt(o.vx * o.vx + o.vy * o.vy + o.vz * o.vz), 1.0, 1e-6) << scalar << " star " << k;
    }
  }
}

TEST_F(ApplyBadInput, OverflowingNumberIsRefused) {
  const auto p = write("overflow.csv", "x_px,y_px\n1,2\n1e400,2\n");
  expect_refused(apply(p), p, 3, {{"x_px"}}, out_dir());
}

TEST_F(ApplyBadInput, EveryScalarGivesTheSameStarsWithinItsPrecision) {
  const auto ref = parse_output(plain_output());
  for (const char* scalar : {"f32", "fixed"}) {
    const RunResult r = apply(plain_, table_, std::string("--scalar ") + scalar);
    ASSERT_EQ(r.status, 0) << scalar << ": " << r.all();
    const auto rows = parse_output(read_text(out_dir() / "o.csv"));
    ASSERT_EQ(rows.size(), ref.size());
    for (std::size_t k = 0; k < rows.size(); ++k) {
      EXPECT_EQ(rows[k].status, ref[k].status) << scalar << " star " << k;
      EXPECT_NEAR(rows[k].vx, ref[k].vx, 1e-6) << scalar << " star " << k;
      EXPECT_NEAR(rows[k].vy, ref[k].vy, 1e-6) << scalar << " star " << k;
    }
  }
}

// --- the table ----------------------------------------------------------------

TEST_F(ApplyBadInput, MissingTableIsRefused) {
  const fs::path t = in_dir() / "no-such-table.bin";
  expect_refused(apply(plain_, t), t, 0, {{""}}, out_dir());
}

TEST_F(ApplyBadInput, EmptyTableIsRefused) {
  const auto t = write_table("empty.bin", {});
  expect_refused(apply(plain_, t), t, 0, {{"short", "empty", "too_short"}}, out_dir());
}

TEST_F(ApplyBadInput, TruncatedTableIsRefused) {
  auto bytes = fit_baseline().table;
  for (std::size_t len : {std::size_t{10}, std::size_t{35}, bytes.size() / 2, bytes.size() - 1}) {
    const auto t = write_table("trunc.bin", std::vector<std::uint8_t>(bytes.begin(), bytes.begin() + static_cast<std::ptrdiff_t>(len)));
    expect_refused(apply(plain_, t), t, 0, {{"short", "truncated", "too_short", "size"}}, out_dir());
  }
}

TEST_F(ApplyBadInput, AlteredTableIsRefused) {
  auto bytes = fit_baseline().table;
  bytes[bytes.size() / 3] ^= 0x10u;
  const auto t = write_table("altered.bin", bytes);
  expect_refused(apply(plain_, t), t, 0, {{"crc"}}, out_dir());
}

TEST_F(ApplyBadInput, TableWithBadMagicIsRefused) {
  auto bytes = fit_baseline().table;
  bytes[0] = 'X';
  const auto t = write_table("magic.bin", bytes);
  expect_refused(apply(plain_, t), t, 0, {{"magic"}}, out_dir());
}

TEST_F(ApplyBadInput, TableForALargerMeshThanTheRuntimeCapacityIsRefused) {
  // apply's runtime is compiled for the format's limit (128 x 128 nodes): a
  // correctly sealed table one node wider must be refused, not read past.
  st::RegularMesh s;
  s.nx = 129;
  s.ny = 4;
  s.margin = 2.0;
  const auto t = write_table("huge.bin", st::pack_beyond_limits(st::regular_model(s), ScalarKind::kF32));
  expect_refused(apply(plain_, t), t, 0, {{"capacity", "dimension"}}, out_dir());
}

TEST_F(ApplyBadInput, TableAtTheRuntimeCapacityIsAccepted) {
  st::RegularMesh s;
  s.nx = 128;
  s.ny = 128;
  s.margin = 2.0;
  s.width = 4096;
  s.height = 4096;
  s.f = 12000.0;
  s.x0 = 2047.5;
  s.y0 = 2047.5;
  const auto t = write_table("largest.bin", st::pack(st::regular_model(s), ScalarKind::kFixed));
  const RunResult r = apply(plain_, t);
  ASSERT_EQ(r.status, 0) << r.all();
  EXPECT_EQ(parse_output(read_text(out_dir() / "o.csv")).size(), 30u);
}

TEST_F(ApplyBadInput, ResealedTableWithANaNIsRefused) {
  st::RegularMesh s;
  auto bytes = st::pack(st::regular_model(s), ScalarKind::kF64);
  const auto g = starcal::common::table_geometry(8, s.nx, s.ny);
  starcal::common::put_f64(bytes.data() + starcal::common::scalar_offset(g, g.cell_index + 5), std::nan(""));
  st::reseal(bytes);
  const auto t = write_table("nan.bin", bytes);
  expect_refused(apply(plain_, t), t, 0, {{"finite", "non_finite"}}, out_dir());
}

TEST_F(ApplyBadInput, OutputThatCannotBeWrittenLeavesNothing) {
  write_text(out_dir() / "a-file", "x");
  const fs::path o = out_dir() / "a-file" / "o.csv";
  const RunResult r = run_cli("apply --table " + quote(table_) + " " + quote(plain_) + " --out " + quote(o), in_dir());
  expect_refused(r, o, 0, {{"cannot", "not a directory", "error"}}, out_dir(), {"a-file"});
}

TEST_F(ApplyBadInput, ExistingOutputSurvivesAFailedApply) {
  write_text(out_dir() / "o.csv", "old");
  const auto p = write("text.csv", "x_px,y_px\n1,2\nthree,4\n");
  expect_refused(apply(p), p, 3, {{"not a number"}}, out_dir(), {"o.csv"});
  EXPECT_EQ(read_text(out_dir() / "o.csv"), "old");
}

// --- inspect --------------------------------------------------------------------

class InspectBadInput : public ApplyBadInput {
 protected:
  RunResult inspect(const fs::path& t) { return run_cli("inspect " + quote(t), in_dir()); }
};

TEST_F(InspectBadInput, FittedTableIsVerified) {
  const RunResult r = inspect(table_);
  EXPECT_EQ(r.status, 0) << r.all();
  EXPECT_NE(lower(r.output).find("crc"), std::string::npos) << r.output;
}

TEST_F(InspectBadInput, CraftedTablesOfEveryKindAreVerified) {
  for (ScalarKind k : {ScalarKind::kF64, ScalarKind::kF32, ScalarKind::kFixed}) {
    const auto t = write_table("kind.bin", st::pack(st::regular_model(st::RegularMesh{}), k));
    const RunResult r = inspect(t);
    EXPECT_EQ(r.status, 0) << "kind " << int(k) << ": " << r.all();
  }
}

TEST_F(InspectBadInput, EmptyFileIsRefused) {
  const auto t = write_table("empty.bin", {});
  expect_refused(inspect(t), t, 0, {{"short", "empty", "too_short"}}, out_dir());
}

TEST_F(InspectBadInput, MissingFileIsRefused) {
  const fs::path t = in_dir() / "nothing.bin";
  expect_refused(inspect(t), t, 0, {{""}}, out_dir());
}

TEST_F(InspectBadInput, TruncatedTableIsRefusedAtEveryLength) {
  const auto bytes = fit_baseline().table;
  for (std::size_t len = 0; len < bytes.size(); len += (len < 64 ? 1 : 97)) {
    const auto t = write_table("trunc.bin", std::vector<std::uint8_t>(bytes.begin(), bytes.begin() + static_cast<std::ptrdiff_t>(len)));
    const RunResult r = inspect(t);
    ASSERT_NE(r.status, 0) << "length " << len << " accepted";
    ASSERT_LT(r.status, 128) << "length " << len << " crashed: " << r.all();
    ASSERT_NE(r.errors.find("trunc.bin"), std::string::npos) << r.errors;
  }
}

TEST_F(InspectBadInput, AlteredByteIsRefusedWithTheCrcReason) {
  auto bytes = fit_baseline().table;
  bytes[bytes.size() - 20] ^= 0x01u;
  const auto t = write_table("altered.bin", bytes);
  expect_refused(inspect(t), t, 0, {{"crc"}}, out_dir());
}

TEST_F(InspectBadInput, ResealedTableWithAFoldedCellIsRefused) {
  st::RegularMesh s;
  auto bytes = st::pack(st::regular_model(s), ScalarKind::kF64);
  const auto g = starcal::common::table_geometry(8, s.nx, s.ny);
  std::vector<std::uint8_t> a(bytes.begin() + static_cast<std::ptrdiff_t>(starcal::common::scalar_offset(g, g.node_x_index + 6)),
                              bytes.begin() + static_cast<std::ptrdiff_t>(starcal::common::scalar_offset(g, g.node_x_index + 7)));
  std::copy(bytes.begin() + static_cast<std::ptrdiff_t>(starcal::common::scalar_offset(g, g.node_x_index + 7)),
            bytes.begin() + static_cast<std::ptrdiff_t>(starcal::common::scalar_offset(g, g.node_x_index + 8)),
            bytes.begin() + static_cast<std::ptrdiff_t>(starcal::common::scalar_offset(g, g.node_x_index + 6)));
  std::copy(a.begin(), a.end(), bytes.begin() + static_cast<std::ptrdiff_t>(starcal::common::scalar_offset(g, g.node_x_index + 7)));
  st::reseal(bytes);
  const auto t = write_table("folded.bin", bytes);
  expect_refused(inspect(t), t, 0, {{"mesh", "bad_mesh", "convex", "fold"}}, out_dir());
}

// --- export-c -------------------------------------------------------------------

TEST_F(InspectBadInput, ExportOfAnAlteredTableWritesNothing) {
  auto bytes = fit_baseline().table;
  bytes[40] ^= 0x80u;
  const auto t = write_table("altered.bin", bytes);
  const RunResult r = run_cli("export-c " + quote(t) + " --out " + quote(out_dir() / "table.h") + " --symbol tbl", in_dir());
  expect_refused(r, t, 0, {{"crc"}}, out_dir());
}

TEST_F(InspectBadInput, ExportToAPathThatCannotBeWrittenLeavesNothing) {
  write_text(out_dir() / "a-file", "x");
  const fs::path h = out_dir() / "a-file" / "table.h";
  const RunResult r = run_cli("export-c " + quote(table_) + " --out " + quote(h) + " --symbol tbl", in_dir());
  expect_refused(r, h, 0, {{"cannot", "not a directory", "error"}}, out_dir(), {"a-file"});
}

}  // namespace

// --- the temperature (a table with a temperature model) -------------------------

namespace {

/// The baseline table with a fixed temperature model appended (calibrated
/// over [-20, 60] °C around 20 °C).
std::vector<std::uint8_t> thermal_table() {
  starcal::common::ThermalModel m;
  m.reference_c = 20.0;
  m.lo_c = -20.0;
  m.hi_c = 60.0;
  m.order = 2;
  m.d1[starcal::common::thp::kF] = 0.075;
  m.d2[starcal::common::thp::kF] = 2e-4;
  m.d1[starcal::common::thp::kX0] = 0.04;
  m.d1[starcal::common::thp::kY0] = -0.03;
  for (std::size_t k = 0; k < 9u; ++k) m.d1[starcal::common::thp::kRx + k] = 0.001;
  std::vector<std::uint8_t> b = fit_baseline().table;
  std::size_t size = b.size();
  b.resize(size + 1024u);
  EXPECT_EQ(starcal::common::append_thermal_block(b.data(), size, b.size(), m), starcal::common::EncodeError::kNone);
  b.resize(size);
  return b;
}

/// The centroids with a temperature_c column: t(k) per row.
template <typename F>
std::string centroids_with_temperature(F t) {
  std::string s = "x_px,y_px,temperature_c\n";
  int k = 0;
  for (const auto& l : lines_of(centroids_csv())) {
    if (l == "x_px,y_px") continue;
    s += l + "," + t(k++) + "\n";
  }
  return s;
}

}  // namespace

TEST_F(ApplyBadInput, TemperatureColumnGivesEachRowItsOpticsAndFlagsTheClamped) {
  const auto t = write_table("thermal.bin", thermal_table());
  const auto p = write("temps.csv", centroids_with_temperature([](int k) {
    return std::string(k % 3 == 0 ? "20" : (k % 3 == 1 ? "45.5" : "90"));
  }));
  const RunResult r = apply(p, t);
  ASSERT_EQ(r.status, 0) << r.all();
  const auto rows = parse_output(read_text(out_dir() / "o.csv"));
  const auto plain = parse_output(plain_output());
  ASSERT_EQ(rows.size(), plain.size());
  for (std::size_t k = 0; k < rows.size(); ++k) {
    const bool outside = k % 3 == 2;
    EXPECT_EQ((rows[k].status & 64) != 0, outside) << k;
    EXPECT_EQ(rows[k].status & ~64, plain[k].status) << k;
    if (outside) EXPECT_NE(rows[k].status_names.find("temperature_outside_calibration"), std::string::npos);
    // At the reference temperature the table's own optics: the plain table's stars.
    if (k % 3 == 0) {
      EXPECT_EQ(rows[k].xc, plain[k].xc) << k;
      EXPECT_EQ(rows[k].vx, plain[k].vx) << k;
    } else {
      EXPECT_NE(rows[k].vx, plain[k].vx) << k;
    }
  }
}

TEST_F(ApplyBadInput, TemperatureOptionAppliesToEveryRow) {
  const auto t = write_table("thermal.bin", thermal_table());
  const auto p = write("temps.csv", centroids_with_temperature([](int) { return std::string("20"); }));
  const RunResult r = apply(p, t, "--temperature 90");
  ASSERT_EQ(r.status, 0) << r.all();
  for (const auto& o : parse_output(read_text(out_dir() / "o.csv"))) EXPECT_NE(o.status & 64, 0);
  const RunResult at_ref = apply(plain_, t, "--temperature 20");
  ASSERT_EQ(at_ref.status, 0) << at_ref.all();
  expect_same_stars(read_text(out_dir() / "o.csv"), plain_output());
}

TEST_F(ApplyBadInput, RowWithoutAFiniteTemperatureIsRefused) {
  const auto t = write_table("thermal.bin", thermal_table());
  for (const std::string bad : {"", "nan", "inf", "warm"}) {
    const auto p = write("temps.csv", centroids_with_temperature([&](int k) { return k == 4 ? bad : std::string("21"); }));
    expect_refused(apply(p, t), p, 6, {{"temperature_c"}, {"finite"}}, out_dir());
  }
}

TEST_F(ApplyBadInput, TableWithATemperatureModelNeedsATemperature) {
  const auto t = write_table("thermal.bin", thermal_table());
  expect_refused(apply(plain_, t), t, 0, {{"temperature"}}, out_dir());
  const RunResult r = apply(plain_, t, "--temperature nan");  // an option, not a file: named as such
  EXPECT_NE(r.status, 0) << r.all();
  EXPECT_LT(r.status, 128) << r.all();
  EXPECT_NE(r.errors.find("--temperature: must be a finite number"), std::string::npos) << r.errors;
  EXPECT_TRUE(entries(out_dir()).empty()) << joined(entries(out_dir()));
}

TEST_F(ApplyBadInput, ATemperatureThatIsNotOneDecimalNumberIsRefused) {
  // "" was read as 0 degC and "0x14" as 20 degC: the whole text must be one
  // finite decimal number, as for every numeric option.
  const auto t = write_table("thermal.bin", thermal_table());
  for (const std::string bad : {"", "0x14", "20C", " 20", "1e", "-300"}) {
    SCOPED_TRACE("'" + bad + "'");
    const RunResult r = apply(plain_, t, "--temperature " + quote(bad));
    EXPECT_NE(r.status, 0) << r.all();
    EXPECT_LT(r.status, 128) << r.all();
    EXPECT_NE(r.errors.find("--temperature"), std::string::npos) << r.errors;
    EXPECT_NE(r.errors.find("finite number"), std::string::npos) << r.errors;
    EXPECT_TRUE(entries(out_dir()).empty()) << joined(entries(out_dir()));
  }
  const RunResult ok = apply(plain_, t, "--temperature 20.0");
  EXPECT_EQ(ok.status, 0) << ok.all();
}

TEST_F(ApplyBadInput, TableWithoutATemperatureModelOnlyCopiesTheColumn) {
  const auto p = write("temps.csv", centroids_with_temperature([](int k) { return k == 3 ? std::string() : std::string("77"); }));
  const RunResult r = apply(p);
  ASSERT_EQ(r.status, 0) << r.all();
  expect_same_stars(read_text(out_dir() / "o.csv"), plain_output());
}

TEST_F(ApplyBadInput, InspectShowsTheTemperatureModel) {
  const auto t = write_table("thermal.bin", thermal_table());
  const RunResult r = run_cli("inspect " + quote(t), in_dir());
  ASSERT_EQ(r.status, 0) << r.all();
  EXPECT_NE(r.output.find("(temperature model)"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("calibrated -20.00 .. 60.00 °C, usable -25.00 .. 65.00 °C"), std::string::npos) << r.output;
  const RunResult j = run_cli("inspect --json " + quote(t), in_dir());
  ASSERT_EQ(j.status, 0) << j.all();
  EXPECT_NE(j.output.find("\"thermal\": {"), std::string::npos) << j.output;
  EXPECT_NE(j.output.find("\"reference_c\": 20.0"), std::string::npos) << j.output;
  const RunResult none = run_cli("inspect --json " + quote(table_), in_dir());
  EXPECT_NE(none.output.find("\"thermal\": null"), std::string::npos) << none.output;
}
