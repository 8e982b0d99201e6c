// Outputs that must never destroy anything, through the real CLI: an output
// that is an input or another output (also through a symbolic or hard
// link), an output that exists as a FIFO, a device, a socket or a folder,
// an output folder another run is writing, names at the 255-byte limit; and,
// through the library, the temporaries a SIGTERM would leave.
#include <fcntl.h>
#include <signal.h>
#include <sys/file.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>

#include <cstring>

#include "starcal/ground/io/atomic_file.hpp"
#include "support/cli_contract.hpp"

namespace {

using namespace starcal::badinput;

class OutputSafety : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_TRUE(fit_baseline().ok) << fit_baseline().why;
    fs::create_directories(out_dir());
    campaign_ = dir() / "campaign.csv";
    fs::copy_file(fit_baseline().dir / "plain" / "campaign.csv", campaign_);
    campaign_text_ = read_text(campaign_);
    table_ = dir() / "table.bin";
    write_bytes(table_, fit_baseline().table);
    centroids_ = dir() / "centroids.csv";
    write_text(centroids_, "x_px,y_px\n100.5,200.25\n511.5,511.5\n");
  }
  fs::path dir() const { return tmp_.path(); }
  fs::path out_dir() const { return tmp_.path() / "out"; }
  RunResult fit(const fs::path& table, const fs::path& report, const std::string& extra = "") {
    return run_cli("fit " + quote(campaign_) + " --table " + quote(table) + " --report " + quote(report) +
                       (extra.empty() ? "" : " " + extra),
                   dir());
  }
  /// Refused, naming `named` and one of `words`, with the inputs unchanged.
  void expect_refused_and_inputs_kept(const RunResult& r, const fs::path& named,
                                      const std::vector<std::string>& words) {
    EXPECT_NE(r.status, 0) << "accepted; output:\n" << r.all();
    EXPECT_LT(r.status, 128) << r.all();
    EXPECT_NE(r.errors.find(named.filename().string()), std::string::npos) << r.errors;
    bool any = false;
    for (const auto& w : words) any = any || lower(r.errors).find(lower(w)) != std::string::npos;
    EXPECT_TRUE(any) << "none of {" << joined(words) << "} in:\n" << r.errors;
    EXPECT_EQ(read_text(campaign_), campaign_text_) << "the campaign was changed";
    EXPECT_EQ(read_bytes(table_), fit_baseline().table) << "the table was changed";
    EXPECT_EQ(read_text(centroids_), "x_px,y_px\n100.5,200.25\n511.5,511.5\n") << "the centroids were changed";
    for (const auto& e : entries(dir())) {
      EXPECT_EQ(e.rfind(".sc-", 0), std::string::npos) << "temporary left behind: " << e;
    }
    for (const auto& e : entries(out_dir())) {
      EXPECT_EQ(e.rfind(".sc-", 0), std::string::npos) << "temporary left behind: " << e;
    }
  }
  TempDir tmp_{"outputs"};
  fs::path campaign_, table_, centroids_;
  std::string campaign_text_;
};

// --- an output that is an input or another output ----------------------------

TEST_F(OutputSafety, FitTableOverTheCampaignIsRefused) {
  const RunResult r = fit(campaign_, out_dir() / "r.json");
  expect_refused_and_inputs_kept(r, campaign_, {"same file"});
  EXPECT_TRUE(entries(out_dir()).empty()) << joined(entries(out_dir()));
}

TEST_F(OutputSafety, FitReportOverTheCampaignIsRefused) {
  const RunResult r = fit(out_dir() / "t.bin", campaign_);
  expect_refused_and_inputs_kept(r, campaign_, {"same file"});
  EXPECT_TRUE(entries(out_dir()).empty()) << joined(entries(out_dir()));
}

TEST_F(OutputSafety, FitTableOverTheValidationSetIsRefused) {
  const fs::path val = dir() / "validation.csv";
  fs::copy_file(fit_baseline().dir / "sim" / "validation.csv", val);
  const std::string before = read_text(val);
  const RunResult r = fit(val, out_dir() / "r.json", "--validation " + quote(val));
  expect_refused_and_inputs_kept(r, val, {"same file"});
  EXPECT_EQ(read_text(val), before) << "the validation set was changed";
}

TEST_F(OutputSafety, FitTableThroughASymlinkToTheCampaignIsRefused) {
  const fs::path link = out_dir() / "t.bin";
  fs::create_symlink(campaign_, link);
  const RunResult r = fit(link, out_dir() / "r.json");
  expect_refused_and_inputs_kept(r, link, {"same file"});
  EXPECT_TRUE(fs::is_symlink(link));
}

TEST_F(OutputSafety, FitReportThroughAHardLinkToTheCampaignIsRefused) {
  const fs::path link = out_dir() / "r.json";
  fs::create_hard_link(campaign_, link);
  const RunResult r = fit(out_dir() / "t.bin", link);
  expect_refused_and_inputs_kept(r, link, {"same file"});
  EXPECT_EQ(read_text(link), campaign_text_);
}

TEST_F(OutputSafety, FitTableAndReportOnTheSamePathAreRefused) {
  const RunResult r = fit(out_dir() / "x", out_dir() / "x");
  expect_refused_and_inputs_kept(r, out_dir() / "x", {"same file"});
  EXPECT_TRUE(entries(out_dir()).empty()) << joined(entries(out_dir()));
}

TEST_F(OutputSafety, FitTableAndReportSpelledDifferentlyAreRefused) {
  const RunResult r = fit(out_dir() / "x", out_dir() / "." / "x");
  expect_refused_and_inputs_kept(r, out_dir() / "x", {"same file"});
  EXPECT_TRUE(entries(out_dir()).empty()) << joined(entries(out_dir()));
}

TEST_F(OutputSafety, FitReportThatIsAPlotFileIsRefused) {
  // The plot folder holds zone-residuals.svg: a report of that name in it
  // would be overwritten by the plot (or the plot by the report).
  fs::create_directories(out_dir() / "p");
  const RunResult r = fit(out_dir() / "t.bin", out_dir() / "p" / "zone-residuals.svg", "--plots " + quote(out_dir() / "p"));
  expect_refused_and_inputs_kept(r, out_dir() / "p" / "zone-residuals.svg", {"same file"});
}

TEST_F(OutputSafety, ApplyOutputOverTheTableIsRefused) {
  const RunResult r = run_cli("apply --table " + quote(table_) + " " + quote(centroids_) + " --out " + quote(table_), dir());
  expect_refused_and_inputs_kept(r, table_, {"same file"});
}

TEST_F(OutputSafety, ApplyOutputOverTheInputThroughASymlinkIsRefused) {
  const fs::path link = out_dir() / "o.csv";
  fs::create_symlink(centroids_, link);
  const RunResult r = run_cli("apply --table " + quote(table_) + " " + quote(centroids_) + " --out " + quote(link), dir());
  expect_refused_and_inputs_kept(r, link, {"same file"});
}

TEST_F(OutputSafety, ExportOverTheTableThroughAHardLinkIsRefused) {
  const fs::path link = out_dir() / "t.h";
  fs::create_hard_link(table_, link);
  const RunResult r = run_cli("export-c " + quote(table_) + " --out " + quote(link) + " --symbol T", dir());
  expect_refused_and_inputs_kept(r, link, {"same file"});
}

TEST_F(OutputSafety, SimulateOutputsThatAreTheSameFileAreRefused) {
  // campaign.csv is a link to validation.csv: writing both would leave one.
  write_text(out_dir() / "validation.csv", "old");
  fs::create_symlink(out_dir() / "validation.csv", out_dir() / "campaign.csv");
  const RunResult r = run_cli("simulate --out " + quote(out_dir()) + " --lattice 4 --frames 2 --validation-points 3", dir());
  expect_refused_and_inputs_kept(r, out_dir() / "campaign.csv", {"same file"});
  EXPECT_EQ(read_text(out_dir() / "validation.csv"), "old");
  EXPECT_FALSE(fs::exists(out_dir() / "truth.json"));
}

TEST_F(OutputSafety, SkyReportOverItsOwnTableIsRefusedBeforeTheRun) {
  // Tables, plots and report of the sky test are one output set: a report
  // named as one of the tables (sky_zone.bin) would replace it.
  const fs::path tables = out_dir() / "tables";
  const RunResult r = run_cli("sky --frames 20 --table-dir " + quote(tables) + " --report " +
                                  quote(tables / "sky_zone.bin"),
                              dir());
  expect_refused_and_inputs_kept(r, tables / "sky_zone.bin", {"same file"});
  EXPECT_FALSE(fs::exists(tables / "sky_polynomial.bin"));
  EXPECT_EQ(r.output.find("sky test:"), std::string::npos) << "refused only after the run:\n" << r.output;
}

TEST_F(OutputSafety, SkyWritesItsTablesWithTheReport) {
  const fs::path tables = out_dir() / "tables";
  const RunResult r = run_cli("sky --frames 20 --table-dir " + quote(tables) + " --report " + quote(out_dir() / "sky.json"), dir());
  ASSERT_EQ(r.status, 0) << r.all();
  EXPECT_GT(fs::file_size(tables / "sky_zone.bin"), 0u);
  EXPECT_GT(fs::file_size(tables / "sky_polynomial.bin"), 0u);
  EXPECT_GT(fs::file_size(out_dir() / "sky.json"), 0u);
}

// --- an output that exists and is not a regular file -------------------------

TEST_F(OutputSafety, FitReportOnAFifoIsRefusedWithoutOpeningIt) {
  const fs::path fifo = out_dir() / "r.json";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0) << std::strerror(errno);
  const RunResult r = fit(out_dir() / "t.bin", fifo);
  expect_refused_and_inputs_kept(r, fifo, {"fifo"});
  EXPECT_TRUE(fs::is_fifo(fifo)) << "the FIFO was replaced";
  EXPECT_FALSE(fs::exists(out_dir() / "t.bin"));
}

TEST_F(OutputSafety, FitReportOnACharacterDeviceIsRefused) {
  // Through a link to /dev/null: the device itself is never at risk, even
  // on the code before the check (a rename replaces the link, not /dev/null).
  const fs::path link = out_dir() / "r.json";
  fs::create_symlink("/dev/null", link);
  const RunResult r = fit(out_dir() / "t.bin", link);
  expect_refused_and_inputs_kept(r, link, {"character device"});
  EXPECT_TRUE(fs::is_symlink(link)) << "the link to the device was replaced";
  EXPECT_FALSE(fs::exists(out_dir() / "t.bin"));
}

TEST_F(OutputSafety, FitTableOnASocketIsRefused) {
  const fs::path sock = out_dir() / "t.bin";
  const int fd = ::socket(AF_UNIX, SOCK_STREAM, 0);
  ASSERT_GE(fd, 0);
  sockaddr_un addr{};
  addr.sun_family = AF_UNIX;
  ASSERT_LT(sock.string().size(), sizeof addr.sun_path);
  std::strcpy(addr.sun_path, sock.c_str());
  ASSERT_EQ(::bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr), 0) << std::strerror(errno);
  const RunResult r = fit(sock, out_dir() / "r.json");
  ::close(fd);
  expect_refused_and_inputs_kept(r, sock, {"socket"});
  EXPECT_TRUE(fs::is_socket(sock)) << "the socket was replaced";
  EXPECT_FALSE(fs::exists(out_dir() / "r.json"));
}

TEST_F(OutputSafety, ApplyOutputOnAFifoIsRefused) {
  const fs::path fifo = out_dir() / "o.csv";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  const RunResult r = run_cli("apply --table " + quote(table_) + " " + quote(centroids_) + " --out " + quote(fifo), dir());
  expect_refused_and_inputs_kept(r, fifo, {"fifo"});
  EXPECT_TRUE(fs::is_fifo(fifo));
}

TEST_F(OutputSafety, ExportOutputOnACharacterDeviceIsRefused) {
  const fs::path link = out_dir() / "t.h";
  fs::create_symlink("/dev/null", link);
  const RunResult r = run_cli("export-c " + quote(table_) + " --out " + quote(link) + " --symbol T", dir());
  expect_refused_and_inputs_kept(r, link, {"character device"});
  EXPECT_TRUE(fs::is_symlink(link));
}

// --- an output that is a symbolic link ------------------------------------------
//
// Every link here is made in the test's own folder; the real /dev/stdout is
// never named. Under the test runner stdout is a file (.run.stdout), so a
// link to /proc/self/fd/1 stats as a regular file: the case where a rename
// used to replace the link (under root, /dev/stdout itself) and exit 0.

TEST_F(OutputSafety, FitTableThroughALinkToProcSelfFdIsRefusedAndTheLinkKept) {
  const fs::path link = out_dir() / "t.bin";
  fs::create_symlink("/proc/self/fd/1", link);
  const RunResult r = fit(link, out_dir() / "r.json");
  expect_refused_and_inputs_kept(r, link, {"/proc"});
  EXPECT_NE(r.errors.find("standard output"), std::string::npos) << r.errors;
  EXPECT_TRUE(fs::is_symlink(link)) << "the link was replaced by a file";
  EXPECT_EQ(fs::read_symlink(link), fs::path("/proc/self/fd/1"));
  EXPECT_FALSE(fs::exists(out_dir() / "r.json"));
}

TEST_F(OutputSafety, EveryCommandRefusesAnOutputLinkedToProcSelfFd) {
  const fs::path link = out_dir() / "fd1";
  fs::create_symlink("/proc/self/fd/1", link);
  const std::vector<std::string> commands{
      "fit " + quote(campaign_) + " --table " + quote(out_dir() / "t.bin") + " --report " + quote(link),
      "fit " + quote(campaign_) + " --table " + quote(out_dir() / "t.bin") + " --report " +
          quote(out_dir() / "r.json") + " --export-opencv " + quote(link),
      "apply --table " + quote(table_) + " " + quote(centroids_) + " --out " + quote(link),
      "export-c " + quote(table_) + " --out " + quote(link) + " --symbol T",
      "sky --frames 20 --report " + quote(link),
  };
  for (const auto& c : commands) {
    SCOPED_TRACE(c);
    const RunResult r = run_cli(c, dir());
    expect_refused_and_inputs_kept(r, link, {"/proc"});
    EXPECT_TRUE(fs::is_symlink(link)) << "the link was replaced by a file";
    EXPECT_FALSE(fs::exists(out_dir() / "t.bin"));
  }
}

TEST_F(OutputSafety, AnOutputFolderLinkedIntoASystemFolderIsRefused) {
  // /proc: nothing can be created there even on the code before the check,
  // so the test cannot write into a system folder whatever the code does.
  const fs::path link = out_dir() / "sys";
  fs::create_symlink("/proc", link);
  const std::vector<std::string> commands{
      "fit " + quote(campaign_) + " --table " + quote(out_dir() / "t.bin") + " --report " +
          quote(out_dir() / "r.json") + " --plots " + quote(link / "starcal-plots"),
      "fit " + quote(campaign_) + " --table " + quote(out_dir() / "t.bin") + " --report " +
          quote(out_dir() / "r.json") + " --plots /proc/starcal-plots",
      "simulate --out " + quote(link / "starcal-sim") + " --lattice 4 --frames 2 --validation-points 3",
      "demo --out /proc/starcal-demo",
      "sky --frames 20 --plots " + quote(link / "starcal-plots"),
  };
  for (const auto& c : commands) {
    SCOPED_TRACE(c);
    const RunResult r = run_cli(c, dir());
    EXPECT_NE(r.status, 0) << r.all();
    EXPECT_LT(r.status, 128) << r.all();
    EXPECT_NE(r.errors.find("system folder /proc"), std::string::npos) << r.errors;
    EXPECT_TRUE(fs::is_symlink(link));
    EXPECT_FALSE(fs::exists(out_dir() / "t.bin"));
  }
}

TEST_F(OutputSafety, AReportOnADescriptorPathIsRefusedNamingTheReason) {
  // Only paths whose folder resolves into /proc, where nothing can be
  // created even by code without the check (never /dev/stdout itself: a
  // rename onto it would replace the machine's link).
  for (const std::string target : {"/dev/fd/1", "/proc/self/fd/1"}) {
    SCOPED_TRACE(target);
    const RunResult r = fit(out_dir() / "t.bin", target);
    EXPECT_NE(r.status, 0) << r.all();
    EXPECT_NE(r.errors.find("system folder"), std::string::npos) << r.errors;
    EXPECT_NE(r.errors.find("standard output"), std::string::npos) << r.errors;
    EXPECT_EQ(r.errors.find("No such file"), std::string::npos) << r.errors;
    EXPECT_FALSE(fs::exists(out_dir() / "t.bin"));
  }
}

TEST_F(OutputSafety, AnOutputLinkedToAFifoIsRefusedAndTheLinkKept) {
  const fs::path fifo = dir() / "pipe";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0) << std::strerror(errno);
  const fs::path link = out_dir() / "r.json";
  fs::create_symlink(fifo, link);
  const RunResult r = fit(out_dir() / "t.bin", link);
  expect_refused_and_inputs_kept(r, link, {"fifo"});
  EXPECT_TRUE(fs::is_symlink(link));
  EXPECT_TRUE(fs::is_fifo(fifo));
}

TEST_F(OutputSafety, ADanglingOutputLinkIsRefusedAndKept) {
  const fs::path link = out_dir() / "r.json";
  fs::create_symlink(dir() / "nowhere" / "r.json", link);
  const RunResult r = fit(out_dir() / "t.bin", link);
  expect_refused_and_inputs_kept(r, link, {"does not exist"});
  EXPECT_TRUE(fs::is_symlink(link));
  EXPECT_FALSE(fs::exists(dir() / "nowhere"));
}

TEST_F(OutputSafety, AnOutputLinkedToARegularFileIsWrittenThroughTheLink) {
  // A chain of two links ending at a regular file in another folder: the
  // file is replaced with the new table, both links stay links.
  fs::create_directories(dir() / "store");
  const fs::path real = dir() / "store" / "table.bin";
  write_text(real, "old table");
  const fs::path hop = dir() / "store" / "current.bin";
  fs::create_symlink("table.bin", hop);  // relative: resolved beside the link
  const fs::path link = out_dir() / "t.bin";
  fs::create_symlink(hop, link);
  const RunResult r = fit(link, out_dir() / "r.json");
  ASSERT_EQ(r.status, 0) << r.all();
  EXPECT_TRUE(fs::is_symlink(link)) << "the link was replaced by a file";
  EXPECT_TRUE(fs::is_symlink(hop)) << "the second link was replaced by a file";
  EXPECT_EQ(read_bytes(real), fit_baseline().table);
  for (const auto& e : entries(dir() / "store")) EXPECT_EQ(e.rfind(".sc-", 0), std::string::npos) << e;
}

// --- one set at a time ---------------------------------------------------------

TEST_F(OutputSafety, FitIntoAFolderAnotherRunIsWritingIsRefused) {
  // Another run holds the output folder's lock (as a fit does while it
  // writes its set): this fit must not interleave its files with that set.
  const int fd = ::open(out_dir().c_str(), O_RDONLY | O_DIRECTORY);
  ASSERT_GE(fd, 0);
  ASSERT_EQ(::flock(fd, LOCK_EX | LOCK_NB), 0);
  const RunResult r = fit(out_dir() / "t.bin", out_dir() / "r.json");
  ::close(fd);
  expect_refused_and_inputs_kept(r, out_dir(), {"another starcal run"});
  EXPECT_TRUE(entries(out_dir()).empty()) << joined(entries(out_dir()));
}

TEST(StagedOutputsSignals, SigtermWhileStagedLeavesNoTemporaryAndNoTarget) {
  TempDir d("outputs-signal");
  const fs::path a = d / "table.bin", b = d / "report.json";
  write_text(b, "earlier report");
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    const starcal::ground::FileRole outs[] = {{a, "table"}, {b, "report"}};
    starcal::ground::StagedOutputs set({}, outs);
    set.stage(a, std::string_view("new table"));
    set.stage(b, std::string_view("new report"));
    ::raise(SIGTERM);  // as if the user stopped the run before the renames
    ::_exit(0);        // not reached when SIGTERM ends the process
  }
  int status = 0;
  ASSERT_EQ(::waitpid(child, &status, 0), child);
  EXPECT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGTERM) << "status " << status;
  EXPECT_FALSE(fs::exists(a)) << "a half set was committed";
  EXPECT_EQ(read_text(b), "earlier report");
  const auto names = entries(d.path());
  EXPECT_EQ(names.size(), 1u) << "left behind: " << joined(names);
}

TEST_F(OutputSafety, InspectTellsAReportFromAnotherRunOfTheTable) {
  // What a kill -9 between the renames can leave: the new table beside the
  // earlier report (or the reverse). The report records the table's size and
  // CRC-32; inspect --report compares them.
  ASSERT_EQ(fit(out_dir() / "t.bin", out_dir() / "r.json").status, 0);
  ASSERT_EQ(fit(out_dir() / "t32.bin", out_dir() / "r32.json", "--scalar f32").status, 0);
  const RunResult same = run_cli("inspect " + quote(out_dir() / "t.bin") + " --report " + quote(out_dir() / "r.json"), dir());
  EXPECT_EQ(same.status, 0) << same.all();
  EXPECT_NE(same.output.find("of this table"), std::string::npos) << same.output;
  const RunResult mixed = run_cli("inspect " + quote(out_dir() / "t.bin") + " --report " + quote(out_dir() / "r32.json"), dir());
  EXPECT_NE(mixed.status, 0) << mixed.all();
  EXPECT_NE(mixed.errors.find("r32.json: this report is not of"), std::string::npos) << mixed.errors;
  const RunResult not_a_report =
      run_cli("inspect " + quote(out_dir() / "t.bin") + " --report " + quote(centroids_), dir());
  EXPECT_NE(not_a_report.status, 0) << not_a_report.all();
  EXPECT_NE(not_a_report.errors.find("centroids.csv"), std::string::npos) << not_a_report.errors;
}

TEST_F(OutputSafety, FitWithoutAReportWritesTheTableAlone) {
  const RunResult r = run_cli("fit " + quote(campaign_) + " --table " + quote(out_dir() / "t.bin"), dir());
  ASSERT_EQ(r.status, 0) << r.all();
  EXPECT_EQ(read_bytes(out_dir() / "t.bin"), fit_baseline().table);
  EXPECT_EQ(entries(out_dir()), std::vector<std::string>{"t.bin"}) << joined(entries(out_dir()));
  EXPECT_NE(r.output.find("(no report)"), std::string::npos) << r.output;
  // With --plots, the plots too, still no report.
  const RunResult p = run_cli("fit " + quote(campaign_) + " --table " + quote(out_dir() / "t2.bin") + " --plots " +
                                  quote(out_dir() / "p"),
                              dir());
  ASSERT_EQ(p.status, 0) << p.all();
  EXPECT_TRUE(fs::exists(out_dir() / "p" / "zone-residuals.svg"));
  EXPECT_EQ(entries(out_dir()).size(), 3u) << joined(entries(out_dir()));
}

// --- names at the 255-byte limit -------------------------------------------------

TEST_F(OutputSafety, FitOutputsWithNamesOf255BytesAreWritten) {
  const std::string long_table = std::string(251, 't') + ".bin";   // 255 bytes
  const std::string long_report = std::string(250, 'r') + ".json";  // 255 bytes
  ASSERT_EQ(long_table.size(), 255u);
  ASSERT_EQ(long_report.size(), 255u);
  const RunResult r = fit(out_dir() / long_table, out_dir() / long_report, "--plots " + quote(out_dir() / "p"));
  ASSERT_EQ(r.status, 0) << r.all();
  EXPECT_EQ(read_bytes(out_dir() / long_table), fit_baseline().table);
  nlohmann::json rep;
  EXPECT_NO_THROW(rep = nlohmann::json::parse(read_text(out_dir() / long_report)));
  for (const auto& e : entries(out_dir())) EXPECT_EQ(e.rfind(".sc-", 0), std::string::npos) << e;
}

TEST_F(OutputSafety, ApplyOutputWithANameOf255BytesIsWritten) {
  const std::string name = std::string(251, 'o') + ".csv";
  const RunResult r = run_cli("apply --table " + quote(table_) + " " + quote(centroids_) + " --out " + quote(out_dir() / name), dir());
  ASSERT_EQ(r.status, 0) << r.all();
  EXPECT_NE(read_text(out_dir() / name).find("xc_px,yc_px,vx,vy,vz,status"), std::string::npos);
}

}  // namespace
