// Input that must be read right or refused, through the real CLI: turntable
// angles written 0..360 or a turn away, reads that must stop (/dev/zero, an
// endless line, bytes after a table), numbers that overflow or are
// malformed, numeric options out of range, and the words of the refusals
// (a file and a line, never ":0:", no library text, short numbers, no 3σ
// figure from a handful of points).
#include <charconv>
#include <cstdio>

#include "support/cli_contract.hpp"

namespace {

using namespace starcal::badinput;

/// Runs the CLI under a 4 GiB address-space limit, so that a reader without
/// bounds fails with an allocation error instead of exhausting the machine.
/// (Not under AddressSanitizer, which reserves more address space than that.)
RunResult run_cli_bounded(const std::string& args, const fs::path& scratch) {
#if defined(__SANITIZE_ADDRESS__)
  return run_cli(args, scratch);
#else
  return run_cli(args, scratch, "ulimit -v 4194304; ");
#endif
}

std::string shortest(double v) {
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

class InputReading : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_TRUE(fit_baseline().ok) << fit_baseline().why;
    fs::create_directories(out_dir());
    table_ = dir() / "table.bin";
    write_bytes(table_, fit_baseline().table);
  }
  const Baseline& base() const { return fit_baseline(); }
  fs::path dir() const { return tmp_.path(); }
  fs::path out_dir() const { return tmp_.path() / "out"; }
  std::size_t line_of_row(std::size_t r) const { return base().comments.size() + 2 + r; }
  fs::path write_campaign(const std::string& text, const std::string& name = "campaign.csv") {
    const fs::path p = dir() / name;
    write_text(p, text);
    return p;
  }
  /// The campaign with each row's fields passed through `edit`.
  std::string edited(const std::function<void(std::vector<std::string>&, std::size_t)>& edit) const {
    std::string text = join_lines(base().comments) + base().header + "\n";
    for (std::size_t r = 0; r < base().rows.size(); ++r) {
      auto f = split(base().rows[r]);
      edit(f, r);
      for (std::size_t k = 0; k < f.size(); ++k) text += (k ? "," : "") + f[k];
      text += "\n";
    }
    return text;
  }
  RunResult fit(const fs::path& campaign, const std::string& extra = "") {
    return run_cli("fit " + quote(campaign) + " --table " + quote(out_dir() / "t.bin") + " --report " +
                       quote(out_dir() / "r.json") + (extra.empty() ? "" : " " + extra),
                   dir());
  }
  /// Refused with nothing written, the message naming `named` and free of
  /// ":0:" and of library text.
  void expect_clean_refusal(const RunResult& r, const std::string& named, const std::vector<std::string>& words) {
    EXPECT_NE(r.status, 0) << "accepted; output:\n" << r.all();
    EXPECT_LT(r.status, 128) << "killed by a signal:\n" << r.all();
    EXPECT_NE(r.errors.find(named), std::string::npos) << "message does not name " << named << ":\n" << r.errors;
    bool any = words.empty();
    for (const auto& w : words) any = any || lower(r.errors).find(lower(w)) != std::string::npos;
    EXPECT_TRUE(any) << "none of {" << joined(words) << "} in:\n" << r.errors;
    for (const char* raw : {":0:", "bad_alloc", "basic_filebuf", "underflow", "[json.exception"}) {
      EXPECT_EQ(r.errors.find(raw), std::string::npos) << "'" << raw << "' in:\n" << r.errors;
    }
    EXPECT_LT(r.errors.size(), 400u) << "message too long:\n" << r.errors;
    EXPECT_TRUE(entries(out_dir()).empty()) << "left behind: " << joined(entries(out_dir()));
  }
  TempDir tmp_{"reading"};
  fs::path table_;
};

// --- turntable angles: wrapped to (-180, 180] ---------------------------------

TEST_F(InputReading, AzimuthsWrittenZeroTo360GiveThePlainTable) {
  const auto p = write_campaign(edited([](std::vector<std::string>& f, std::size_t) {
    double a = std::stod(f[0]);
    if (a < 0) f[0] = shortest(a + 360.0);
  }));
  const RunResult r = fit(p);
  ASSERT_EQ(r.status, 0) << r.all();
  EXPECT_EQ(read_bytes(out_dir() / "t.bin"), base().table) << "the table differs from the plain campaign's";
}

TEST_F(InputReading, AnglesShiftedByATurnGiveThePlainTable) {
  const auto p = write_campaign(edited([](std::vector<std::string>& f, std::size_t) {
    f[0] = shortest(std::stod(f[0]) + 360.0);
    f[1] = shortest(std::stod(f[1]) - 360.0);
  }));
  const RunResult r = fit(p);
  ASSERT_EQ(r.status, 0) << r.all();
  EXPECT_EQ(read_bytes(out_dir() / "t.bin"), base().table) << "the table differs from the plain campaign's";
  const auto rep = nlohmann::json::parse(read_text(out_dir() / "r.json"));
  EXPECT_EQ(rep.at("methods").at("zone").dump(), base().report.at("methods").at("zone").dump());
}

TEST_F(InputReading, AnAngleBeyondTwoTurnsIsRefusedAtItsLine) {
  const auto p = write_campaign(edited([](std::vector<std::string>& f, std::size_t r) {
    if (r == 13) f[1] = "-1000";
  }));
  const RunResult r = fit(p);
  expect_clean_refusal(r, p.filename().string() + ":" + std::to_string(line_of_row(13)) + ":", {"elevation_deg"});
}

// --- reads that must stop ----------------------------------------------------------

TEST_F(InputReading, InspectOfDevZeroEndsWithAMessage) {
  expect_clean_refusal(run_cli_bounded("inspect /dev/zero", dir()), "/dev/zero", {"longer than"});
}

TEST_F(InputReading, ApplyWithATableOnDevZeroEndsWithAMessage) {
  const fs::path csv = dir() / "c.csv";
  write_text(csv, "x_px,y_px\n1,2\n");
  expect_clean_refusal(
      run_cli_bounded("apply --table /dev/zero " + quote(csv) + " --out " + quote(out_dir() / "o.csv"), dir()),
      "/dev/zero", {"longer than"});
}

TEST_F(InputReading, ExportOfDevZeroEndsWithAMessage) {
  expect_clean_refusal(
      run_cli_bounded("export-c /dev/zero --out " + quote(out_dir() / "t.h") + " --symbol T", dir()), "/dev/zero",
      {"longer than"});
}

TEST_F(InputReading, BytesAfterATableAreRefused) {
  auto bytes = base().table;
  bytes.push_back(0);
  const fs::path t = dir() / "long.bin";
  write_bytes(t, bytes);
  expect_clean_refusal(run_cli("inspect " + quote(t), dir()), "long.bin", {"after the end"});
  expect_clean_refusal(run_cli("export-c " + quote(t) + " --out " + quote(out_dir() / "t.h") + " --symbol T", dir()),
                       "long.bin", {"after the end"});
}

TEST_F(InputReading, CampaignOnDevZeroEndsWithAMessageAtLineOne) {
  expect_clean_refusal(run_cli_bounded("fit /dev/zero --table " + quote(out_dir() / "t.bin") + " --report " +
                                           quote(out_dir() / "r.json"),
                                       dir()),
                       "/dev/zero:1:", {"longer than"});
}

TEST_F(InputReading, ApplyInputOnDevZeroEndsWithAMessage) {
  expect_clean_refusal(
      run_cli_bounded("apply --table " + quote(table_) + " /dev/zero --out " + quote(out_dir() / "o.csv"), dir()),
      "/dev/zero:1:", {"longer than"});
}

TEST_F(InputReading, AHugeSingleLineIsRefusedAtItsLine) {
  std::string text = join_lines(base().comments) + base().header + "\n" + base().rows[0] + "\n";
  text += std::string(3u << 20, '7') + ",1,2,3\n";
  const auto p = write_campaign(text);
  expect_clean_refusal(fit(p), p.filename().string() + ":" + std::to_string(line_of_row(1)) + ":", {"longer than"});
}

// --- numbers -------------------------------------------------------------------------

TEST_F(InputReading, ANodeOfOverflowingCentroidsIsRefusedAtItsLine) {
  // Every frame of the node of rows 0..3 at 1e308: the median must not
  // overflow and drop the node as missing; the fit refuses it.
  const auto p = write_campaign(edited([](std::vector<std::string>& f, std::size_t r) {
    if (r < 4) f[2] = "1e308";
  }));
  expect_clean_refusal(fit(p), p.filename().string() + ":" + std::to_string(line_of_row(0)) + ":", {"off the"});
}

TEST_F(InputReading, ANumberWithTwoSignsIsMalformed) {
  std::size_t row = 0;
  for (std::size_t r = 0; r < base().rows.size(); ++r) {
    if (split(base().rows[r])[0] == "-9") row = r;
  }
  const auto p = write_campaign(edited([row](std::vector<std::string>& f, std::size_t r) {
    if (r == row) f[0] = "+-9";
  }));
  expect_clean_refusal(fit(p), p.filename().string() + ":" + std::to_string(line_of_row(row)) + ":",
                       {"not a number"});
}

TEST_F(InputReading, NonFiniteOrNegativeCoreIsRefused) {
  const auto p = write_campaign(join_lines(base().comments) + base().header + "\n" + join_lines(base().rows));
  for (const char* v : {"inf", "nan", "-1", "0", "1e999", "+-3"}) {
    SCOPED_TRACE(v);
    expect_clean_refusal(fit(p, std::string("--core-deg ") + v), "--core-deg", {"finite"});
  }
}

TEST_F(InputReading, NumericFitOptionsOutOfRangeAreRefused) {
  const auto p = write_campaign(join_lines(base().comments) + base().header + "\n" + join_lines(base().rows));
  for (const char* o : {"--stars 0", "--stars -4", "--stars 2.5", "--detector-width 0", "--detector-height -1024",
                        "--detector-width 0x400"}) {
    SCOPED_TRACE(o);
    expect_clean_refusal(fit(p, o), std::string(o).substr(0, std::string(o).find(' ')), {"whole number"});
  }
}

TEST_F(InputReading, ToleranceWidthAndFormatOptionsOutOfRangeAreRefused) {
  const auto p = write_campaign(join_lines(base().comments) + base().header + "\n" + join_lines(base().rows));
  for (const char* o : {"--node-tolerance-deg 0", "--node-tolerance-deg -0.1", "--node-tolerance-deg nan",
                        "--node-tolerance-deg 91", "--plateau-width-c 0", "--plateau-width-c 6", "--plateau-width-c inf"}) {
    SCOPED_TRACE(o);
    expect_clean_refusal(fit(p, o), std::string(o).substr(0, std::string(o).find(' ')), {"finite"});
  }
  expect_clean_refusal(fit(p, "--angle-unit grad"), "--angle-unit", {"deg, rad or arcsec"});
  expect_clean_refusal(fit(p, "--columns x_px"), "--columns", {"EXPECTED=NAME"});
}

TEST_F(InputReading, SimulateWithZeroFramesIsRefused) {
  expect_clean_refusal(run_cli("simulate --out " + quote(out_dir() / "s") + " --frames 0", dir()), "--frames",
                       {"whole number"});
}

TEST_F(InputReading, SimulateRefusesWhatFitWouldRefuse) {
  // Each of these used to write a campaign or validation file that fit then
  // refused (a node with a single frame, 3 x 3 nodes, an empty validation file).
  for (const char* o : {"--frames 1", "--lattice 3", "--validation-points 0"}) {
    SCOPED_TRACE(o);
    expect_clean_refusal(run_cli("simulate --out " + quote(out_dir() / "s") + " " + o, dir()),
                         std::string(o).substr(0, std::string(o).find(' ')), {"whole number"});
    EXPECT_FALSE(fs::exists(out_dir() / "s" / "campaign.csv"));
  }
  // The smallest accepted values give files fit accepts.
  ASSERT_EQ(run_cli("simulate --out " + quote(out_dir() / "s") + " --frames 2 --lattice 4 --validation-points 1", dir())
                .status,
            0);
  const RunResult r = run_cli("fit " + quote(out_dir() / "s" / "campaign.csv") + " --validation " +
                                  quote(out_dir() / "s" / "validation.csv") + " --table " + quote(out_dir() / "t.bin"),
                              dir());
  EXPECT_EQ(r.status, 0) << r.all();
}

TEST_F(InputReading, SimulateWithANegativeSeedIsRefused) {
  expect_clean_refusal(run_cli("simulate --out " + quote(out_dir() / "s") + " --seed -1", dir()), "--seed",
                       {"no sign"});
}

TEST_F(InputReading, SkyOptionsThatAreNotFiniteAreRefused) {
  for (const char* o : {"--trend-window-s inf", "--drift-axis-deg nan", "--period-s inf", "--seed -1",
                        "--campaign-seed -2", "--frames 1"}) {
    SCOPED_TRACE(o);
    expect_clean_refusal(run_cli(std::string("sky ") + o, dir()), std::string(o).substr(0, std::string(o).find(' ')),
                         {"finite", "whole number"});
  }
}

// --- the words of a refusal ------------------------------------------------------------

TEST_F(InputReading, RefusalsWithoutALineSayNoLineZero) {
  auto bytes = base().table;
  bytes[40] ^= 0x01;
  const fs::path t = dir() / "altered.bin";
  write_bytes(t, bytes);
  expect_clean_refusal(run_cli("inspect " + quote(t), dir()), "altered.bin", {"crc"});
  const fs::path csv = dir() / "c.csv";
  write_text(csv, "x_px,y_px\n1,2\n");
  expect_clean_refusal(run_cli("apply --table " + quote(t) + " " + quote(csv) + " --out " + quote(out_dir() / "o.csv"), dir()),
                       "altered.bin", {"crc"});
  expect_clean_refusal(run_cli("apply --table " + quote(dir() / "none.bin") + " " + quote(csv) + " --out " +
                                   quote(out_dir() / "o.csv"),
                               dir()),
                       "none.bin", {"no such file"});
}

TEST_F(InputReading, ACampaignThatIsAFolderIsRefusedInWords) {
  const fs::path folder = dir() / "folder.csv";
  fs::create_directories(folder);
  expect_clean_refusal(fit(folder), "folder.csv", {"folder"});
}

TEST_F(InputReading, AHugeCentroidIsPrintedShort) {
  const auto p = write_campaign(edited([](std::vector<std::string>& f, std::size_t r) {
    if (r < 4) f[2] = "1e300";
  }));
  const RunResult r = fit(p);
  expect_clean_refusal(r, p.filename().string() + ":" + std::to_string(line_of_row(0)) + ":", {"1e+300"});
}

TEST_F(InputReading, ACampaignWhoseNameIsNotUtf8IsFittedAndReported) {
  const auto p = write_campaign(join_lines(base().comments) + base().header + "\n" + join_lines(base().rows),
                                "camp\xff\xfe.csv");
  const RunResult r = fit(p);
  ASSERT_EQ(r.status, 0) << r.all();
  EXPECT_EQ(read_bytes(out_dir() / "t.bin"), base().table);
  nlohmann::json rep;
  ASSERT_NO_THROW(rep = nlohmann::json::parse(read_text(out_dir() / "r.json")));
  EXPECT_NE(rep.at("input").at("campaign").get<std::string>().find("camp"), std::string::npos);
}

TEST_F(InputReading, AValidationSetOfOnePointGivesNo3SigmaFigure) {
  const std::string sim_val = read_text(base().dir / "sim" / "validation.csv");
  std::string header, first;
  for (const auto& l : lines_of(sim_val)) {
    if (l.empty() || l[0] == '#') continue;
    if (header.empty()) header = l;
    else if (first.empty()) first = l;
  }
  const fs::path val = dir() / "one.csv";
  write_text(val, header + "\n" + first + "\n");
  const auto p = write_campaign(join_lines(base().comments) + base().header + "\n" + join_lines(base().rows));
  const RunResult r = fit(p, "--validation " + quote(val));
  ASSERT_EQ(r.status, 0) << r.all();
  const auto rep = nlohmann::json::parse(read_text(out_dir() / "r.json"));
  for (const auto& [name, m] : rep.at("methods").items()) {
    SCOPED_TRACE(name);
    const auto& v = m.at("validation");
    EXPECT_EQ(v.at("points").get<int>(), 1);
    EXPECT_TRUE(v.at("x_3sigma_arcsec").is_null()) << v.dump();
    EXPECT_TRUE(v.at("y_3sigma_arcsec").is_null()) << v.dump();
    EXPECT_NE(v.value("note", "").find("fewer than 10"), std::string::npos) << v.dump();
  }
  EXPECT_TRUE(rep.at("attitude_estimate").at("x_3sigma_arcsec").is_null());
  for (const auto& l : lines_of(r.output)) {
    if (l.rfind("polynomial ", 0) == 0) EXPECT_NE(l.find("n/a"), std::string::npos) << "a 3 sigma figure of one point: " << l;
  }
}

}  // namespace
