// Helpers of the bad-input matrix: run the real `starcal` CLI on
// inputs made in a private temp folder, and check the bad-input contract:
// exit 0 with a correct result, or exit != 0 with "file:line: reason" and no
// output file at all (no partial file, no temporary left beside it).
#pragma once

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <functional>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>
#include <string>
#include <vector>

namespace starcal::badinput {

namespace fs = std::filesystem;

inline std::string quote(const fs::path& p) {
  std::string out = "'";
  for (char c : p.string()) {
    if (c == '\'') out += "'\\''";
    else out += c;
  }
  return out + "'";
}

/// A fresh folder under the system temp dir, removed with everything in it.
class TempDir {
 public:
  explicit TempDir(const std::string& tag) {
    static std::atomic<int> counter{0};
    path_ = fs::temp_directory_path() /
            ("starcal-" + tag + "-" + std::to_string(::getpid()) + "-" + std::to_string(counter++));
    fs::remove_all(path_);
    fs::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const fs::path& path() const { return path_; }
  fs::path operator/(const std::string& name) const { return path_ / name; }

 private:
  fs::path path_;
};

inline std::string read_text(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

inline std::vector<std::uint8_t> read_bytes(const fs::path& p) {
  const std::string s = read_text(p);
  return std::vector<std::uint8_t>(s.begin(), s.end());
}

inline void write_text(const fs::path& p, const std::string& text) {
  std::ofstream out(p, std::ios::binary | std::ios::trunc);
  out << text;
  ASSERT_TRUE(out.good()) << "cannot write " << p;
}

inline void write_bytes(const fs::path& p, const std::vector<std::uint8_t>& bytes) {
  std::ofstream out(p, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
  ASSERT_TRUE(out.good()) << "cannot write " << p;
}

struct RunResult {
  int status = -1;      ///< exit status (128+signal when killed)
  std::string output;   ///< stdout
  std::string errors;   ///< stderr
  std::string all() const { return errors + output; }
};

/// Runs `starcal ARGS` (ARGS already quoted), capturing stdout and stderr;
/// `shell_prefix` (e.g. "ulimit -v N; ") runs in the same shell first.
inline RunResult run_cli(const std::string& args, const fs::path& scratch, const std::string& shell_prefix = "") {
  const fs::path out = scratch / ".run.stdout";
  const fs::path err = scratch / ".run.stderr";
  const std::string cmd = shell_prefix + quote(STARCAL_CLI) + " " + args + " >" + quote(out) + " 2>" + quote(err) +
                          " </dev/null";
  const int raw = std::system(cmd.c_str());
  RunResult r;
  if (raw == -1) return r;
  if (WIFEXITED(raw)) r.status = WEXITSTATUS(raw);
  else if (WIFSIGNALED(raw)) r.status = 128 + WTERMSIG(raw);
  r.output = read_text(out);
  r.errors = read_text(err);
  std::error_code ec;
  fs::remove(out, ec);
  fs::remove(err, ec);
  return r;
}

/// Every entry of a folder (names), ignoring the runner's capture files.
inline std::vector<std::string> entries(const fs::path& dir) {
  std::vector<std::string> names;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    const std::string n = e.path().filename().string();
    if (n.rfind(".run.", 0) == 0) continue;
    names.push_back(n);
  }
  return names;
}

inline std::string joined(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "" : ", ") + x;
  return s;
}

/// The refusal contract: nonzero exit, a message naming `file` (its path or
/// at least its file name), `file:LINE:` when `line` > 0, every `reason_words`
/// (any one of each alternative group, case-insensitive), and `out_dir` holds
/// nothing it did not hold before (`allowed` entries).
inline std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

inline void expect_refused(const RunResult& r, const fs::path& file, int line,
                           const std::vector<std::vector<std::string>>& reason_any_of,
                           const fs::path& out_dir, const std::vector<std::string>& allowed = {}) {
  EXPECT_NE(r.status, 0) << "accepted bad input; output:\n" << r.all();
  EXPECT_LT(r.status, 128) << "killed by a signal (crash?):\n" << r.all();
  const std::string msg = r.errors;
  EXPECT_NE(msg.find(file.filename().string()), std::string::npos)
      << "message does not name the file " << file.filename() << ":\n" << msg;
  if (line > 0) {
    const std::string want = file.filename().string() + ":" + std::to_string(line) + ":";
    EXPECT_NE(msg.find(want), std::string::npos) << "message does not name line " << line << " as '" << want
                                                 << "':\n" << msg;
  }
  const std::string lmsg = lower(msg);
  for (const auto& group : reason_any_of) {
    bool any = false;
    for (const auto& w : group) any = any || lmsg.find(lower(w)) != std::string::npos;
    EXPECT_TRUE(any) << "message gives none of the reasons {" << joined(group) << "}:\n" << msg;
  }
  std::vector<std::string> now = entries(out_dir);
  std::vector<std::string> extra;
  for (const auto& n : now) {
    bool ok = false;
    for (const auto& a : allowed) ok = ok || a == n;
    if (!ok) extra.push_back(n);
  }
  EXPECT_TRUE(extra.empty()) << "left files behind in " << out_dir << ": " << joined(extra);
}

/// Splits a CSV text into lines (keeps no line ends).
inline std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> out;
  std::string cur;
  for (char c : text) {
    if (c == '\n') {
      out.push_back(cur);
      cur.clear();
    } else {
      cur.push_back(c);
    }
  }
  if (!cur.empty()) out.push_back(cur);
  return out;
}

inline std::string join_lines(const std::vector<std::string>& lines, const std::string& eol = "\n") {
  std::string s;
  for (const auto& l : lines) s += l + eol;
  return s;
}

inline std::vector<std::string> split(const std::string& line, char sep = ',') {
  std::vector<std::string> out;
  std::string cur;
  for (char c : line) {
    if (c == sep) {
      out.push_back(cur);
      cur.clear();
    } else {
      cur.push_back(c);
    }
  }
  out.push_back(cur);
  return out;
}

/// The simulated campaign and the fit of its plain file, shared by every test
/// process of one build: made once in a cache folder keyed by the CLI's
/// identity (path, size, mtime), published with an atomic rename.
struct Baseline {
  fs::path dir;                       ///< holds sim/ and plain/{campaign.csv,t.bin,r.json}
  std::vector<std::string> comments;  ///< leading comment lines of the campaign
  std::string header;
  std::vector<std::string> rows;      ///< data rows, in file order
  std::vector<std::uint8_t> table;
  nlohmann::json report;
  bool ok = false;
  std::string why;
};

inline std::string make_baseline_in(const fs::path& dir) {
  fs::create_directories(dir);
  const RunResult sim = run_cli("simulate --out " + quote(dir / "sim") +
                                    " --lattice 6 --frames 4 --validation-points 25 --seed 7",
                                dir);
  if (sim.status != 0) return "simulate failed: " + sim.all();
  fs::create_directories(dir / "plain");
  std::error_code ec;
  fs::copy_file(dir / "sim" / "campaign.csv", dir / "plain" / "campaign.csv", ec);
  if (ec) return "cannot copy the campaign: " + ec.message();
  const RunResult fit = run_cli("fit " + quote(dir / "plain" / "campaign.csv") + " --table " +
                                    quote(dir / "plain" / "t.bin") + " --report " + quote(dir / "plain" / "r.json"),
                                dir);
  if (fit.status != 0) return "fit of the plain campaign failed: " + fit.all();
  write_text(dir / "ok", "ok");
  return "";
}

inline const Baseline& fit_baseline() {
  static Baseline b = [] {
    Baseline x;
    std::error_code ec;
    const auto size = fs::file_size(STARCAL_CLI, ec);
    const auto mtime = fs::last_write_time(STARCAL_CLI, ec).time_since_epoch().count();
    const std::size_t key = std::hash<std::string>{}(std::string(STARCAL_CLI) + "|" + std::to_string(size) + "|" +
                                                     std::to_string(mtime));
    const fs::path final_dir = fs::temp_directory_path() / ("starcal-badinput-cache-" + std::to_string(key));
    if (!fs::exists(final_dir / "ok")) {
      const fs::path tmp = fs::temp_directory_path() /
                           ("starcal-badinput-cache-" + std::to_string(key) + ".tmp" + std::to_string(::getpid()));
      fs::remove_all(tmp, ec);
      x.why = make_baseline_in(tmp);
      if (!x.why.empty()) {
        fs::remove_all(tmp, ec);
        return x;
      }
      fs::rename(tmp, final_dir, ec);  // fails if another process published first: use theirs
      if (ec) fs::remove_all(tmp, ec);
    }
    x.dir = final_dir;
    const std::string text = read_text(final_dir / "plain" / "campaign.csv");
    bool header = false;
    for (const auto& l : lines_of(text)) {
      if (!header && (l.empty() || l[0] == '#')) {
        x.comments.push_back(l);
      } else if (!header) {
        x.header = l;
        header = true;
      } else if (!l.empty()) {
        x.rows.push_back(l);
      }
    }
    x.table = read_bytes(final_dir / "plain" / "t.bin");
    try {
      x.report = nlohmann::json::parse(read_text(final_dir / "plain" / "r.json"));
    } catch (const std::exception& e) {
      x.why = std::string("baseline report: ") + e.what();
      return x;
    }
    x.ok = x.header == "azimuth_deg,elevation_deg,x_px,y_px" && x.rows.size() == 6u * 6u * 4u && !x.table.empty();
    if (!x.ok) {
      x.why = "unexpected simulated campaign in " + final_dir.string() + ": header '" + x.header + "', " +
              std::to_string(x.rows.size()) + " rows";
    }
    return x;
  }();
  return b;
}

}  // namespace starcal::badinput
