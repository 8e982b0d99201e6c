// Bad-input matrix of `starcal fit`, one test per case, through the
// real CLI. Inputs are made in a private temp folder from a small simulated
// campaign. Each case ends in a correct result (the accepted variants give
// the very same table as the plain file) or in exit != 0 with a message
// naming the file, the line where there is one and the reason, and nothing
// written (no table, report, plot folder or temporary).
#include "support/cli_contract.hpp"

namespace {

using namespace starcal::badinput;

class FitBadInput : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_TRUE(fit_baseline().ok) << fit_baseline().why;
    fs::create_directories(out_dir());
  }
  const Baseline& base() const { return fit_baseline(); }
  fs::path in_dir() const { return tmp_.path(); }
  fs::path out_dir() const { return tmp_.path() / "out"; }
  /// The campaign's lines as written: comment lines, header, rows. File line
  /// of data row r (0-based) is comments + 2 + r.
  std::size_t line_of_row(std::size_t r) const { return base().comments.size() + 2 + r; }
  fs::path write_campaign(const std::string& text, const std::string& name = "campaign.csv") {
    const fs::path p = in_dir() / name;
    write_text(p, text);
    return p;
  }
  std::string plain_text() const {
    return join_lines(base().comments) + base().header + "\n" + join_lines(base().rows);
  }
  RunResult fit(const fs::path& campaign, const std::string& extra = "") {
    return run_cli("fit " + quote(campaign) + " --table " + quote(out_dir() / "t.bin") + " --report " +
                       quote(out_dir() / "r.json") + (extra.empty() ? "" : " " + extra),
                   in_dir());
  }
  /// Accepted with the same result as the plain file.
  void expect_same_result(const RunResult& r) {
    ASSERT_EQ(r.status, 0) << r.all();
    const auto table = read_bytes(out_dir() / "t.bin");
    EXPECT_EQ(table, base().table) << "the table differs from the plain file's";
    const auto rep = nlohmann::json::parse(read_text(out_dir() / "r.json"));
    EXPECT_EQ(rep.at("intrinsics"), base().report.at("intrinsics"));
    EXPECT_EQ(rep.at("alignment_rad"), base().report.at("alignment_rad"));
    EXPECT_EQ(rep.at("methods").at("zone").dump(), base().report.at("methods").at("zone").dump());
    for (const auto& e : entries(out_dir())) {
      EXPECT_EQ(e.find(".tmp"), std::string::npos) << "temporary left behind: " << e;
    }
  }
  /// Rows with field `col` (0..3) of row `r` replaced.
  std::string with_field(std::size_t r, std::size_t col, const std::string& value) const {
    auto rows = base().rows;
    auto f = split(rows[r]);
    f[col] = value;
    std::string s;
    for (std::size_t k = 0; k < f.size(); ++k) s += (k ? "," : "") + f[k];
    rows[r] = s;
    return join_lines(base().comments) + base().header + "\n" + join_lines(rows);
  }
  TempDir tmp_{"badinput-fit"};
};

// --- empty, header only, columns ------------------------------------------

TEST_F(FitBadInput, EmptyFileIsRefused) {
  const auto p = write_campaign("");
  expect_refused(fit(p), p, 1, {{"empty", "no header"}}, out_dir());
}

TEST_F(FitBadInput, CommentsOnlyFileIsRefused) {
  const auto p = write_campaign("# nothing here\n#\n");
  expect_refused(fit(p), p, 0, {{"empty", "no header"}}, out_dir());
}

TEST_F(FitBadInput, HeaderOnlyIsRefused) {
  const auto p = write_campaign(base().header + "\n");
  expect_refused(fit(p), p, 1, {{"no data", "no rows", "no frames"}}, out_dir());
}

TEST_F(FitBadInput, UnknownColumnNamesAreRefused) {
  const auto p = write_campaign("az,el,x,y\n" + join_lines(base().rows));
  expect_refused(fit(p), p, 1, {{"azimuth_deg"}, {"lacks", "missing", "required"}}, out_dir());
}

TEST_F(FitBadInput, MissingColumnIsRefused) {
  std::string text = "azimuth_deg,elevation_deg,x_px\n";
  for (const auto& r : base().rows) {
    const auto f = split(r);
    text += f[0] + "," + f[1] + "," + f[2] + "\n";
  }
  const auto p = write_campaign(text);
  expect_refused(fit(p), p, 1, {{"y_px"}}, out_dir());
}

TEST_F(FitBadInput, DuplicatedColumnIsRefused) {
  std::string text = "azimuth_deg,elevation_deg,x_px,y_px,x_px\n";
  for (const auto& r : base().rows) text += r + "," + split(r)[2] + "\n";
  const auto p = write_campaign(text);
  expect_refused(fit(p), p, 1, {{"x_px"}, {"more than once", "duplicate"}}, out_dir());
}

TEST_F(FitBadInput, RowWithTooFewFieldsIsRefused) {
  auto rows = base().rows;
  rows[10] = "1.8,5.4,300.5";
  const auto p = write_campaign(join_lines(base().comments) + base().header + "\n" + join_lines(rows));
  expect_refused(fit(p), p, static_cast<int>(line_of_row(10)), {{"field"}}, out_dir());
}

// --- accepted variants: same result as the plain file ------------------------

TEST_F(FitBadInput, ReorderedColumnsGiveTheSameResult) {
  std::string text = join_lines(base().comments) + "y_px,x_px,elevation_deg,azimuth_deg\n";
  for (const auto& r : base().rows) {
    const auto f = split(r);
    text += f[3] + "," + f[2] + "," + f[1] + "," + f[0] + "\n";
  }
  expect_same_result(fit(write_campaign(text)));
}

TEST_F(FitBadInput, ExtraColumnsGiveTheSameResult) {
  std::string text = join_lines(base().comments) + "frame,azimuth_deg,elevation_deg,note,x_px,y_px,temperature_c\n";
  int k = 0;
  for (const auto& r : base().rows) {
    const auto f = split(r);
    text += std::to_string(k++) + "," + f[0] + "," + f[1] + ",n/a," + f[2] + "," + f[3] + ",21.5\n";
  }
  expect_same_result(fit(write_campaign(text)));
}

TEST_F(FitBadInput, CrlfLineEndsGiveTheSameResult) {
  const std::string text = join_lines(base().comments, "\r\n") + base().header + "\r\n" + join_lines(base().rows, "\r\n");
  expect_same_result(fit(write_campaign(text)));
}

TEST_F(FitBadInput, Utf8BomGivesTheSameResult) {
  expect_same_result(fit(write_campaign("\xEF\xBB\xBF" + plain_text())));
}

TEST_F(FitBadInput, BomCrlfReorderedAndExtraTogetherGiveTheSameResult) {
  std::string text = "\xEF\xBB\xBF# all at once\r\nx_px , y_px,id, elevation_deg,azimuth_deg\r\n";
  for (const auto& r : base().rows) {
    const auto f = split(r);
    text += f[2] + "," + f[3] + ",7," + f[1] + "," + f[0] + "\r\n";
  }
  expect_same_result(fit(write_campaign(text)));
}

// --- field values ------------------------------------------------------------

TEST_F(FitBadInput, NonNumericFieldIsRefused) {
  const auto p = write_campaign(with_field(17, 2, "12.5abc"));
  expect_refused(fit(p), p, static_cast<int>(line_of_row(17)), {{"x_px"}, {"not a number"}}, out_dir());
}

TEST_F(FitBadInput, EmptyFieldIsRefused) {
  const auto p = write_campaign(with_field(3, 1, ""));
  expect_refused(fit(p), p, static_cast<int>(line_of_row(3)), {{"elevation_deg"}, {"empty"}}, out_dir());
}

TEST_F(FitBadInput, NaNIsRefused) {
  const auto p = write_campaign(with_field(40, 3, "nan"));
  expect_refused(fit(p), p, static_cast<int>(line_of_row(40)), {{"y_px"}, {"not finite", "nan"}}, out_dir());
}

TEST_F(FitBadInput, InfinityIsRefused) {
  const auto p = write_campaign(with_field(41, 2, "inf"));
  expect_refused(fit(p), p, static_cast<int>(line_of_row(41)), {{"x_px"}, {"not finite", "inf"}}, out_dir());
}

TEST_F(FitBadInput, NegativeInfinityInAnAngleIsRefused) {
  const auto p = write_campaign(with_field(5, 0, "-infinity"));
  expect_refused(fit(p), p, static_cast<int>(line_of_row(5)), {{"azimuth_deg"}, {"not finite", "inf"}}, out_dir());
}

TEST_F(FitBadInput, OverflowingNumberIsRefused) {
  const auto p = write_campaign(with_field(60, 2, "1e400"));
  expect_refused(fit(p), p, static_cast<int>(line_of_row(60)), {{"x_px"}, {"range", "finite", "number"}}, out_dir());
}

TEST_F(FitBadInput, AbsurdCentroidsOfAWholeNodeAreRefused) {
  // Every frame of one node 1e12 px away: no star tracker produces that; the
  // fit must not write a table built on it.
  std::string text = join_lines(base().comments) + base().header + "\n";
  for (std::size_t r = 0; r < base().rows.size(); ++r) {
    auto f = split(base().rows[r]);
    if (r < 4) f[2] = "1e12";
    text += f[0] + "," + f[1] + "," + f[2] + "," + f[3] + "\n";
  }
  const auto p = write_campaign(text);
  const RunResult r = fit(p);
  expect_refused(r, p, 0, {{"detector", "range", "absurd", "outside", "converge"}}, out_dir());
}

TEST_F(FitBadInput, AbsurdAngleIsRefused) {
  const auto p = write_campaign(with_field(9, 0, "4.5e7"));
  expect_refused(fit(p), p, static_cast<int>(line_of_row(9)), {{"lattice", "range", "azimuth"}}, out_dir());
}

TEST_F(FitBadInput, OneAbsurdFrameIsAbsorbedAsAnOutlier) {
  const RunResult r = fit(write_campaign(with_field(22, 2, "1e9")));
  ASSERT_EQ(r.status, 0) << r.all();
  const auto rep = nlohmann::json::parse(read_text(out_dir() / "r.json"));
  const double f0 = base().report.at("intrinsics").at("f_px").get<double>();
  EXPECT_NEAR(rep.at("intrinsics").at("f_px").get<double>(), f0, 1e-6 * f0);
}

// --- lattice -----------------------------------------------------------------

TEST_F(FitBadInput, LatticeWithAHoleIsFittedAndFlagged) {
  // Drop every frame of one interior node (rows of the same az/el).
  const auto victim = split(base().rows[4 * 14]);
  std::string text = join_lines(base().comments) + base().header + "\n";
  for (const auto& row : base().rows) {
    const auto f = split(row);
    if (f[0] == victim[0] && f[1] == victim[1]) continue;
    text += row + "\n";
  }
  const RunResult r = fit(write_campaign(text));
  ASSERT_EQ(r.status, 0) << r.all();
  const std::string report = read_text(out_dir() / "r.json");
  const std::string lower_report = lower(report);
  EXPECT_TRUE(lower_report.find("missing") != std::string::npos || lower_report.find("synthes") != std::string::npos)
      << "the report does not mention the missing node";
  const RunResult ins = run_cli("inspect " + quote(out_dir() / "t.bin"), in_dir());
  EXPECT_EQ(ins.status, 0) << ins.all();
}

TEST_F(FitBadInput, LatticeWithMostNodesMissingIsRefused) {
  // Keep only the first two rows' worth of nodes per azimuth: the lattice is gone.
  std::string text = join_lines(base().comments) + base().header + "\n";
  std::size_t kept = 0;
  for (std::size_t r = 0; r < base().rows.size(); ++r) {
    if (r % 24 < 8) {  // 2 of each 6 elevations
      text += base().rows[r] + "\n";
      ++kept;
    }
  }
  ASSERT_GT(kept, 0u);
  const auto p = write_campaign(text);
  expect_refused(fit(p), p, 0, {{"lattice", "nodes"}}, out_dir());
}

TEST_F(FitBadInput, NodeOffTheLatticeIsRefused) {
  auto rows = base().rows;
  const std::size_t at = 50;
  rows.insert(rows.begin() + at, "1.234,5.678,600.25,400.75");
  rows.insert(rows.begin() + at + 1, "1.234,5.678,600.26,400.74");
  const auto p = write_campaign(join_lines(base().comments) + base().header + "\n" + join_lines(rows));
  expect_refused(fit(p), p, static_cast<int>(line_of_row(at)), {{"off the lattice"}}, out_dir());
}

TEST_F(FitBadInput, ScatteredPointsWithNoLatticeAreRefusedQuickly) {
  // 50 000 frames at distinct (azimuth, elevation): no lattice at all. The
  // refusal must come from the lattice check (file, line, reason), not from
  // an attempt to allocate a 50 000 x 50 000 node grid.
  std::string text = base().header + "\n";
  text.reserve(50000 * 40);
  for (int k = 0; k < 50000; ++k) {
    const double a = -9.0 + 18.0 * static_cast<double>((k * 7919LL) % 50000) / 50000.0;
    const double e = -9.0 + 18.0 * static_cast<double>((k * 104729LL) % 50000) / 50000.0;
    text += std::to_string(a) + "," + std::to_string(e) + "," + std::to_string(511.5 - 55.0 * a) + "," +
            std::to_string(511.5 - 55.0 * e) + "\n";
  }
  const auto p = write_campaign(text);
  const auto t0 = std::chrono::steady_clock::now();
  const RunResult r = fit(p);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  expect_refused(r, p, 0, {{"lattice"}}, out_dir());
  EXPECT_LT(seconds, 60.0);
}

TEST_F(FitBadInput, NodeWithASingleFrameIsRefused) {
  auto rows = base().rows;
  rows.erase(rows.begin() + 9, rows.begin() + 12);  // node 2: 4 frames -> 1 (row 8 stays)
  const auto p = write_campaign(join_lines(base().comments) + base().header + "\n" + join_lines(rows));
  expect_refused(fit(p), p, static_cast<int>(line_of_row(8)), {{"single frame", "one frame"}}, out_dir());
}

TEST_F(FitBadInput, TooFewNodesIsRefused) {
  // A 2 x 2 lattice (4 nodes, 8 equations for 6 unknowns plus the polynomial's 18).
  std::string text = base().header + "\n";
  for (double a : {-3.0, 3.0})
    for (double e : {-3.0, 3.0})
      for (int k = 0; k < 3; ++k)
        text += std::to_string(a) + "," + std::to_string(e) + "," + std::to_string(511.5 - 100 * a + 0.01 * k) + "," +
                std::to_string(511.5 - 100 * e) + "\n";
  const auto p = write_campaign(text);
  expect_refused(fit(p), p, 0, {{"lattice", "nodes"}}, out_dir());
}

TEST_F(FitBadInput, FewerCoreNodesThanUnknownsWidensTheCore) {
  // Nodes are at ±1.8, ±5.4, ±9 deg: a 0.5 deg core holds none of them.
  const RunResult r = fit(write_campaign(plain_text()), "--core-deg 0.5");
  ASSERT_EQ(r.status, 0) << r.all();
  const auto rep = nlohmann::json::parse(read_text(out_dir() / "r.json"));
  EXPECT_TRUE(rep.dump().find("widen") != std::string::npos) << "the report does not say that the core was widened";
}

// --- files -------------------------------------------------------------------

TEST_F(FitBadInput, MissingCampaignFileIsRefused) {
  const fs::path p = in_dir() / "no-such-campaign.csv";
  expect_refused(fit(p), p, 0, {{"cannot open", "no such", "not found", "does not exist"}}, out_dir());
}

TEST_F(FitBadInput, CampaignThatIsAFolderIsRefused) {
  const fs::path p = in_dir() / "folder.csv";
  fs::create_directories(p);
  expect_refused(fit(p), p, 0, {{""}}, out_dir());
}

TEST_F(FitBadInput, BadValidationFileIsRefusedNamingIt) {
  const auto camp = write_campaign(plain_text());
  const auto val = write_campaign(base().header + "\n1.0,2.0,300.0,nan\n", "validation.csv");
  const RunResult r = fit(camp, "--validation " + quote(val));
  expect_refused(r, val, 2, {{"not finite", "nan"}}, out_dir());
}

TEST_F(FitBadInput, TableOutputThatCannotBeWrittenLeavesNothing) {
  const auto camp = write_campaign(plain_text());
  write_text(out_dir() / "a-file", "x");
  const fs::path table = out_dir() / "a-file" / "t.bin";  // parent is a file: ENOTDIR, even for root
  const RunResult r = run_cli("fit " + quote(camp) + " --table " + quote(table) + " --report " +
                                  quote(out_dir() / "r.json"),
                              in_dir());
  expect_refused(r, table, 0, {{"cannot", "not a directory", "error"}}, out_dir(), {"a-file"});
}

TEST_F(FitBadInput, ReportOutputThatCannotBeWrittenLeavesNoTableEither) {
  const auto camp = write_campaign(plain_text());
  write_text(out_dir() / "a-file", "x");
  const fs::path report = out_dir() / "a-file" / "r.json";
  const RunResult r = run_cli("fit " + quote(camp) + " --table " + quote(out_dir() / "t.bin") + " --report " +
                                  quote(report),
                              in_dir());
  expect_refused(r, report.parent_path(), 0, {{"cannot", "not a directory", "error"}}, out_dir(), {"a-file"});
}

TEST_F(FitBadInput, PlotFolderThatCannotBeWrittenLeavesNothing) {
  const auto camp = write_campaign(plain_text());
  write_text(out_dir() / "a-file", "x");
  const fs::path plots = out_dir() / "a-file" / "plots";
  const RunResult r = run_cli("fit " + quote(camp) + " --table " + quote(out_dir() / "t.bin") + " --report " +
                                  quote(out_dir() / "r.json") + " --plots " + quote(plots),
                              in_dir());
  expect_refused(r, plots, 0, {{"cannot", "not a directory", "error"}}, out_dir(), {"a-file"});
}

TEST_F(FitBadInput, ExistingOutputsSurviveAFailedFit) {
  // A failed fit must leave earlier outputs exactly as they were.
  write_text(out_dir() / "t.bin", "old table");
  write_text(out_dir() / "r.json", "{\"old\": true}");
  const auto p = write_campaign(with_field(30, 3, "oops"));
  const RunResult r = fit(p);
  expect_refused(r, p, static_cast<int>(line_of_row(30)), {{"not a number"}}, out_dir(), {"t.bin", "r.json"});
  EXPECT_EQ(read_text(out_dir() / "t.bin"), "old table");
  EXPECT_EQ(read_text(out_dir() / "r.json"), "{\"old\": true}");
}

TEST_F(FitBadInput, ReportFailureKeepsAnEarlierTableAsItWas) {
  // "Anything else means nothing was written": a fit that fails on its last
  // output must not have replaced (or deleted) the table of an earlier run.
  const auto camp = write_campaign(plain_text());
  write_text(out_dir() / "t.bin", "table of an earlier run");
  write_text(out_dir() / "a-file", "x");
  const fs::path report = out_dir() / "a-file" / "r.json";
  const RunResult r = run_cli("fit " + quote(camp) + " --table " + quote(out_dir() / "t.bin") + " --report " +
                                  quote(report),
                              in_dir());
  expect_refused(r, report.parent_path(), 0, {{"cannot", "not a directory", "error"}}, out_dir(), {"a-file", "t.bin"});
  ASSERT_TRUE(fs::exists(out_dir() / "t.bin")) << "the earlier table was deleted";
  EXPECT_EQ(read_text(out_dir() / "t.bin"), "table of an earlier run") << "the earlier table was replaced";
}

TEST_F(FitBadInput, ReportPathThatIsAFolderKeepsAnEarlierTable) {
  // The report's folder exists, so the up-front checks pass; the report path
  // itself is a folder, so only writing it fails: after the table's bytes are
  // ready but before any rename, so the earlier table must be untouched and
  // no temporary left behind.
  const auto camp = write_campaign(plain_text());
  write_text(out_dir() / "t.bin", "table of an earlier run");
  fs::create_directory(out_dir() / "r.json");
  const RunResult r = run_cli("fit " + quote(camp) + " --table " + quote(out_dir() / "t.bin") + " --report " +
                                  quote(out_dir() / "r.json") + " --plots " + quote(out_dir() / "plots"),
                              in_dir());
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.all().find("r.json"), std::string::npos) << r.all();
  EXPECT_NE(r.all().find("folder"), std::string::npos) << r.all();
  EXPECT_EQ(read_text(out_dir() / "t.bin"), "table of an earlier run") << "the earlier table was replaced";
  const auto names = entries(out_dir());
  EXPECT_EQ(names.size(), 2u) << joined(names);  // t.bin and the r.json folder: no temporaries, no plots
}

TEST_F(FitBadInput, UnknownScalarIsRefused) {
  const auto camp = write_campaign(plain_text());
  const RunResult r = fit(camp, "--scalar f16");
  EXPECT_NE(r.status, 0);
  EXPECT_TRUE(entries(out_dir()).empty()) << joined(entries(out_dir()));
}

// --- messages ---------------------------------------------------------------

TEST_F(FitBadInput, APinholeFitRefusalNamesTheCampaign) {
  // Azimuths of the wrong sign: the centroids do not move with the turntable
  // as the pinhole model expects. The solver's message now names the file.
  auto rows = base().rows;
  for (auto& row : rows) {
    auto f = split(row);
    f[0] = f[0].rfind('-', 0) == 0 ? f[0].substr(1) : "-" + f[0];
    row.clear();
    for (std::size_t k = 0; k < f.size(); ++k) row += (k ? "," : "") + f[k];
  }
  const auto p = write_campaign(join_lines(base().comments) + base().header + "\n" + join_lines(rows));
  const RunResult r = fit(p);
  EXPECT_NE(r.status, 0) << r.all();
  EXPECT_NE(r.errors.find(p.string() + ": pinhole fit"), std::string::npos) << r.errors;
  EXPECT_FALSE(fs::exists(out_dir() / "t.bin"));
}

TEST_F(FitBadInput, ATemperatureJustOutOfRangeIsPrintedWithTheDigitsThatMakeItSo) {
  std::string text = join_lines(base().comments) + base().header + ",temperature_c\n";
  for (std::size_t k = 0; k < base().rows.size(); ++k) text += base().rows[k] + (k == 3 ? ",-100.0001\n" : ",20\n");
  const auto p = write_campaign(text);
  const RunResult r = fit(p);
  EXPECT_NE(r.status, 0) << r.all();
  EXPECT_NE(r.errors.find(p.string() + ":" + std::to_string(line_of_row(3))), std::string::npos) << r.errors;
  EXPECT_NE(r.errors.find("-100.0001 degC is out of range"), std::string::npos) << r.errors;
}

TEST_F(FitBadInput, ACampaignFileGivenTwiceIsRefused) {
  const auto p = write_campaign(plain_text());
  const fs::path link = in_dir() / "again.csv";
  fs::create_symlink(p, link);
  for (const fs::path& second : {p, in_dir() / "." / "campaign.csv", link}) {
    SCOPED_TRACE(second.string());
    const RunResult r = fit(p, quote(second));
    EXPECT_NE(r.status, 0) << r.all();
    EXPECT_NE(r.errors.find("given twice"), std::string::npos) << r.errors;
    EXPECT_FALSE(fs::exists(out_dir() / "t.bin"));
  }
}

}  // namespace
