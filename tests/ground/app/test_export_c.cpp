// `starcal export-c` for real firmware builds, through the real CLI: the
// header only declares (extern "C"), the one definition goes to --source or
// to the header's NAME_IMPLEMENTATION block; --section and --align place it;
// unusable symbols, alignments and sections are refused with a message and
// nothing written. (That the output links once from C and C++ is the ctest
// export_c.links_once.)
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "starcal/ground/table/table_report.hpp"
#include "support/cli_contract.hpp"
#include "support/synthetic_table.hpp"

#define starcal_golden_table_f32_IMPLEMENTATION  // this file holds the golden table's one definition here
#include "firmware/golden/table_f32.h"

namespace {

using namespace starcal::badinput;

class ExportC : public ::testing::Test {
 protected:
  void SetUp() override {
    table_ = dir_ / "t.bin";
    write_bytes(table_, std::vector<std::uint8_t>(starcal_golden_table_f32,
                                                  starcal_golden_table_f32 + starcal_golden_table_f32_size));
  }
  RunResult export_c(const std::string& args) { return run_cli("export-c " + quote(table_) + " " + args, dir_.path()); }
  /// Refused: nonzero exit, the message names the option and says why, and no output exists.
  void expect_refused(const std::string& args, const std::string& option, const std::string& why) {
    const RunResult r = export_c("--out " + quote(dir_ / "out.h") + " --source " + quote(dir_ / "out.c") + " " + args);
    EXPECT_NE(r.status, 0) << args;
    EXPECT_NE(r.errors.find(option), std::string::npos) << args << ": " << r.all();
    EXPECT_NE(r.errors.find(why), std::string::npos) << args << ": " << r.all();
    EXPECT_FALSE(fs::exists(dir_ / "out.h")) << args;
    EXPECT_FALSE(fs::exists(dir_ / "out.c")) << args;
  }
  TempDir dir_{"export-c"};
  fs::path table_;
};

TEST_F(ExportC, HeaderDeclaresAndSourceDefines) {
  const RunResult r = export_c("--out " + quote(dir_ / "cal.h") + " --source " + quote(dir_ / "cal.c") + " --symbol cal");
  ASSERT_EQ(r.status, 0) << r.all();
  const std::string h = read_text(dir_ / "cal.h");
  const std::string c = read_text(dir_ / "cal.c");
  EXPECT_NE(h.find("extern \"C\" {"), std::string::npos);
  EXPECT_NE(h.find("extern const uint8_t cal[cal_LEN];"), std::string::npos);
  EXPECT_NE(h.find("extern const size_t cal_size;"), std::string::npos);
  EXPECT_NE(h.find("#define cal_LEN 3636u"), std::string::npos);
  EXPECT_EQ(h.find("= {"), std::string::npos) << "the header must not define the bytes";
  EXPECT_EQ(h.find("cal_IMPLEMENTATION"), std::string::npos);
  EXPECT_NE(c.find("#include \"cal.h\""), std::string::npos);
  EXPECT_NE(c.find("const uint8_t cal[cal_LEN] = {"), std::string::npos);
  EXPECT_NE(c.find("0x53,0x43,0x41,0x4c,"), std::string::npos);  // "SCAL"
  EXPECT_NE(c.find("aligned(8)"), std::string::npos);               // the default alignment
}

TEST_F(ExportC, SingleHeaderDefinesOnlyUnderTheImplementationMacro) {
  const RunResult r = export_c("--out " + quote(dir_ / "cal.h") + " --symbol cal");
  ASSERT_EQ(r.status, 0) << r.all();
  const std::string h = read_text(dir_ / "cal.h");
  const auto guard = h.find("#if defined(cal_IMPLEMENTATION) && !defined(cal_DEFINED)");
  const auto def = h.find("const uint8_t cal[cal_LEN] = {");
  ASSERT_NE(guard, std::string::npos);
  ASSERT_NE(def, std::string::npos);
  EXPECT_LT(guard, def);
  EXPECT_NE(h.find("extern const uint8_t cal[cal_LEN];"), std::string::npos);
}

TEST_F(ExportC, SectionAndAlignmentPlaceTheArray) {
  const RunResult r = export_c("--out " + quote(dir_ / "cal.h") + " --source " + quote(dir_ / "cal.c") +
                               " --symbol cal --section .calibration --align 4096");
  ASSERT_EQ(r.status, 0) << r.all();
  const std::string c = read_text(dir_ / "cal.c");
  EXPECT_NE(c.find("__attribute__((aligned(4096), section(\".calibration\")))"), std::string::npos) << c.substr(0, 600);
  EXPECT_NE(c.find("#error"), std::string::npos) << "a compiler that cannot place it must stop, not ignore it";
  for (const char* ok : {"1", "4", "64", "65536"}) {
    EXPECT_EQ(export_c("--out " + quote(dir_ / "a.h") + " --symbol cal --align " + ok).status, 0) << ok;
  }
}

TEST_F(ExportC, RefusesSymbolsThatAreNotUsableCIdentifiers) {
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"NULL", "standard C macro"},    {"int", "C keyword"},          {"9abc", "starts with a letter"},
      {"uint8_t", "_t"},               {"size_t", "_t"},              {"class", "C++ keyword"},
      {"bool", "C keyword"},           {"and", "C++ keyword"},        {"errno", "standard C macro"},
      {"_table", "reserved"},          {"a__b", "reserved"},          {"tab-le", "not allowed"},
      {std::string(48, 'a'), "longer than 47"}};
  for (const auto& [symbol, why] : cases) expect_refused("--symbol " + quote(symbol), "--symbol", why);
  expect_refused("--symbol ''", "--symbol", "empty");
}

TEST_F(ExportC, RefusesAlignmentsThatAreNotPowersOfTwoInRange) {
  for (const char* bad : {"0", "3", "6", "48", "131072", "x", "-8", "8k", "1e3", ""}) {
    expect_refused(std::string("--symbol cal --align '") + bad + "'", "--align", "power of two");
  }
}

TEST_F(ExportC, RefusesUnusableSectionNames) {
  expect_refused("--symbol cal --section 'a b'", "--section", "not allowed");
  expect_refused("--symbol cal --section 'x\"y'", "--section", "not allowed");
  expect_refused("--symbol cal --section ''", "--section", "empty");
}

TEST_F(ExportC, RefusesCStandardLibraryNamesAndMacros) {
  // Each of these compiles into a clash with <stdio.h>, <stdint.h>, ... in a
  // translation unit that includes both (or is reserved for the library).
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"stdin", "C standard library"},  {"stdout", "C standard library"}, {"printf", "C standard library"},
      {"malloc", "C standard library"}, {"UINT8_MAX", "<stdint.h>"},      {"INT64_C", "<stdint.h>"},
      {"EINVAL", "<errno.h>"},          {"SIGINT", "<signal.h>"},          {"PRId32", "<inttypes.h>"},
      {"strtab", "reserved for the C library"}, {"memtable", "reserved for the C library"},
      {"isready", "reserved for the C library"}, {"LC_TABLE", "<locale.h>"}};
  for (const auto& [symbol, why] : cases) expect_refused("--symbol " + quote(symbol), "--symbol", why);
  // Ordinary names stay usable.
  for (const char* ok : {"cal", "calibration_table", "fw_table", "Stdin_table", "E", "INT_table", "tbl"}) {
    const RunResult r = export_c("--out " + quote(dir_ / "ok.h") + " --symbol " + ok);
    EXPECT_EQ(r.status, 0) << ok << ": " << r.all();
  }
}

TEST_F(ExportC, RefusesSectionsThatWouldRunOrMisplaceTheBytes) {
  for (const char* bad : {".init_array", ".init_array.00100", ".fini_array", ".preinit_array", ".ctors", ".dtors",
                          ".text", ".text.startup", ".init", ".fini", ".bss", ".tdata", ".got", ".plt"}) {
    expect_refused(std::string("--symbol cal --section ") + bad, "--section", "toolchain");
  }
  const RunResult r = export_c("--out " + quote(dir_ / "ok.h") + " --symbol cal --section .rodata.starcal");
  EXPECT_EQ(r.status, 0) << r.all();
}

TEST_F(ExportC, FileNamesCannotInjectLinesIntoTheGeneratedC) {
  // The header's name goes into the source's #include "..." line: a quote
  // or a backslash there is refused.
  const RunResult q = export_c("--out " + quote(dir_ / "a\"b.h") + " --source " + quote(dir_ / "a.c") + " --symbol cal");
  EXPECT_NE(q.status, 0) << q.all();
  EXPECT_NE(q.errors.find("#include"), std::string::npos) << q.all();
  EXPECT_FALSE(fs::exists(dir_ / "a.c"));
  // The source's name goes into a // comment of the header: a newline in it
  // would end the comment and put the rest of the name in the code.
  const std::string source = "x.c\n#error injected\n";
  const RunResult n = export_c("--out " + quote(dir_ / "n.h") + " --source " + quote(dir_ / source) + " --symbol cal");
  ASSERT_EQ(n.status, 0) << n.all();
  const std::string h = read_text(dir_ / "n.h");
  EXPECT_EQ(h.find("\n#error injected"), std::string::npos) << h.substr(0, 800);
  EXPECT_NE(h.find("x.c?#error injected?"), std::string::npos) << h.substr(0, 800);
}

TEST_F(ExportC, RefusesOneFileForBothOutputs) {
  const RunResult r = export_c("--out " + quote(dir_ / "cal.h") + " --source " + quote(dir_ / "cal.h") + " --symbol cal");
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.errors.find("same file"), std::string::npos) << r.all();
  EXPECT_FALSE(fs::exists(dir_ / "cal.h"));
}

TEST_F(ExportC, ASourceThatCannotBeWrittenLeavesNoHeader) {
  const RunResult r = export_c("--out " + quote(dir_ / "cal.h") + " --source " + quote(dir_ / "missing" / "cal.c") +
                               " --symbol cal");
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.errors.find("cal.c"), std::string::npos) << r.all();
  EXPECT_FALSE(fs::exists(dir_ / "cal.h"));
}

}  // namespace

// A table of one kind can be loaded by a runtime of another: an f64 table of
// a 9000-px detector loads in double and float, but fixed point's premises
// stop at 8192 px. Asked for the fixed-point firmware, export-c refuses it and
// writes nothing; asked for double (or by default, the table's own kind), it
// writes it.
TEST_F(ExportC, RefusesATableTheNamedRuntimeWouldNotLoad) {
  starcal::testing::RegularMesh wide;
  wide.width = wide.height = 9000;
  wide.f = 27000.0;
  wide.x0 = wide.y0 = 4500.25;
  const auto bytes = starcal::testing::pack(starcal::testing::regular_model(wide), starcal::common::ScalarKind::kF64);
  ASSERT_FALSE(bytes.empty());
  const auto check = starcal::ground::check_table(bytes);
  ASSERT_EQ(check.as_f64, starcal::common::TableStatus::kOk);
  ASSERT_EQ(check.as_fixed, starcal::common::TableStatus::kOutOfRange);
  write_bytes(table_, bytes);
  expect_refused("--symbol cal --scalar fixed", "--scalar fixed", "out_of_range");
  expect_refused("--symbol cal --scalar q16", "--scalar", "f64, f32 or fixed");
  for (const char* ok : {"--scalar f64", "--scalar f32", ""}) {
    const RunResult r = export_c("--out " + quote(dir_ / "cal.h") + " --symbol cal " + ok);
    EXPECT_EQ(r.status, 0) << ok << ": " << r.all();
    EXPECT_TRUE(fs::exists(dir_ / "cal.h")) << ok;
  }
}
