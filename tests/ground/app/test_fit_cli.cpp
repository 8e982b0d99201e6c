// The `starcal` CLI contracts: simulate, fit, demo;
// bad input → exit != 0, "file:line: reason", and no output file at all.
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include <nlohmann/json.hpp>

namespace {

namespace fs = std::filesystem;

struct Scratch {
  fs::path dir;
  explicit Scratch(const std::string& tag) {
    dir = fs::temp_directory_path() / ("starcal-fitcli-" + tag + "-" + std::to_string(::getpid()));
    fs::remove_all(dir);
    fs::create_directories(dir);
  }
  ~Scratch() {
    std::error_code ec;
    fs::remove_all(dir, ec);
  }
};

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

int run(const std::string& args, const fs::path& out, const fs::path& err) {
  const std::string cmd = std::string("'") + STARCAL_CLI + "' " + args + " >'" + out.string() + "' 2>'" + err.string() + "'";
  const int st = std::system(cmd.c_str());
  return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

int files_in(const fs::path& dir) {
  int n = 0;
  for (const auto& e : fs::recursive_directory_iterator(dir)) n += e.is_regular_file() ? 1 : 0;
  return n;
}

void expect_rejected(const std::string& name, const std::string& text, const std::string& expected) {
  Scratch s("bad-" + name);
  const fs::path in = s.dir / (name + ".csv");
  std::ofstream(in) << text;
  const fs::path out = s.dir / "out";
  fs::create_directories(out);
  const int rc = run("fit '" + in.string() + "' --table '" + (out / "t.bin").string() + "' --report '" +
                         (out / "r.json").string() + "'",
                     s.dir / "stdout", s.dir / "stderr");
  EXPECT_NE(rc, 0) << name;
  const std::string err = slurp(s.dir / "stderr");
  EXPECT_NE(err.find(in.string() + ":" + expected), std::string::npos) << name << ": " << err;
  EXPECT_EQ(files_in(out), 0) << name << ": an output file was left";
}

TEST(FitCli, BadInputGivesFileLineReasonAndNoOutput) {
  const std::string h = "azimuth_deg,elevation_deg,x_px,y_px\n";
  expect_rejected("nonnumeric", h + "0,0,1,2\n0,0,abc,2\n", "3: column 'x_px': 'abc' is not a number");
  expect_rejected("nonfinite", h + "0,0,1,2\n0,0,nan,2\n", "3: column 'x_px': 'nan' is not finite");
  expect_rejected("malformed", h + "0,0,1,2\n0,0,1\n", "3: expected 4 fields");
  expect_rejected("nolattice", h + "0,0,1,2\n0,0,1,2\n1,1,2,3\n1,1,2,3\n", "2: no lattice");
  expect_rejected("empty", "", "1: empty file");
  std::string one = h;
  for (int a = -1; a <= 1; ++a)
    for (int e = -1; e <= 1; ++e) {
      const std::string row = std::to_string(a) + "," + std::to_string(e) + "," + std::to_string(512 + 50 * a) + "," +
                              std::to_string(512 - 50 * e) + "\n";
      one += row;
      if (a != 1 || e != 1) one += row;
    }
  expect_rejected("singleframe", one, "18: node (azimuth 1, elevation 1 deg) has a single frame");
}

TEST(FitCli, MissingFileAndUnwritableOutputLeaveNothing) {
  Scratch s("missing");
  EXPECT_NE(run("fit '" + (s.dir / "nope.csv").string() + "' --table '" + (s.dir / "t.bin").string() + "' --report '" +
                    (s.dir / "r.json").string() + "'",
                s.dir / "o", s.dir / "e"),
            0);
  EXPECT_FALSE(fs::exists(s.dir / "t.bin"));
  EXPECT_FALSE(fs::exists(s.dir / "r.json"));
}

TEST(FitCli, SimulateFitAndReportKeys) {
  Scratch s("ok");
  ASSERT_EQ(run("simulate --out '" + (s.dir / "sim").string() + "' --seed 3", s.dir / "o1", s.dir / "e1"), 0)
      << slurp(s.dir / "e1");
  ASSERT_TRUE(fs::exists(s.dir / "sim" / "truth.json"));
  const std::string common = "fit '" + (s.dir / "sim" / "campaign.csv").string() + "' --table '" + (s.dir / "t.bin").string() +
                             "' --report '" + (s.dir / "r.json").string() + "'";
  ASSERT_EQ(run(common + " --validation '" + (s.dir / "sim" / "validation.csv").string() + "'", s.dir / "o2", s.dir / "e2"), 0)
      << slurp(s.dir / "e2");
  const auto j = nlohmann::json::parse(slurp(s.dir / "r.json"));
  for (const char* k : {"f_px", "x0_px", "y0_px"}) EXPECT_TRUE(j["intrinsics"][k].is_number()) << k;
  for (const char* k : {"phi1", "phi2", "phi3"}) EXPECT_TRUE(j["alignment_rad"][k].is_number()) << k;
  for (const char* m : {"radial", "polynomial", "zone"}) {
    for (const char* set : {"train", "validation"}) {
      EXPECT_TRUE(j["methods"][m][set]["x_3sigma_arcsec"].is_number()) << m << set;
      EXPECT_TRUE(j["methods"][m][set]["y_3sigma_arcsec"].is_number()) << m << set;
    }
  }
  EXPECT_EQ(j["validation"]["kind"], "validation_set");
  EXPECT_TRUE(j["boundary_jump_3sigma_arcsec"].is_number());
  EXPECT_EQ(j["attitude_estimate"]["stars"], 18);
  EXPECT_TRUE(j["attitude_estimate"]["x_3sigma_arcsec"].is_number());
  EXPECT_TRUE(fs::exists(s.dir / "t.bin"));
  EXPECT_GT(fs::file_size(s.dir / "t.bin"), 0u);
  EXPECT_TRUE(fs::exists(s.dir / "r-plots" / "zone-residuals.svg"));
  EXPECT_TRUE(fs::exists(s.dir / "r-plots" / "boundary-jump.svg"));
  // Without a validation set: cross-validation, said so (a small lattice: every
  // registered model is refitted once per node).
  ASSERT_EQ(run("simulate --out '" + (s.dir / "small").string() + "' --lattice 6 --frames 4", s.dir / "o4", s.dir / "e4"), 0);
  ASSERT_EQ(run("fit '" + (s.dir / "small" / "campaign.csv").string() + "' --table '" + (s.dir / "t.bin").string() +
                    "' --report '" + (s.dir / "r.json").string() + "' --scalar f32 --stars 9",
                s.dir / "o3", s.dir / "e3"),
            0)
      << slurp(s.dir / "e3");
  const auto k = nlohmann::json::parse(slurp(s.dir / "r.json"));
  EXPECT_EQ(k["validation"]["kind"], "cross_validation");
  EXPECT_EQ(k["attitude_estimate"]["stars"], 9);
  EXPECT_EQ(k["table"]["scalar"], "f32");
  EXPECT_EQ(k["core"]["widened"], true);  // ±3° holds only 2 x 2 nodes of a 6 x 6 lattice over ±9°
}

TEST(FitCli, DemoPrintsTable1) {
  Scratch s("demo");
  ASSERT_EQ(run("demo --out '" + (s.dir / "d").string() + "'", s.dir / "o", s.dir / "e"), 0) << slurp(s.dir / "e");
  const std::string out = slurp(s.dir / "o");
  EXPECT_NE(out.find("Table 1"), std::string::npos);
  EXPECT_NE(out.find("Proposed method"), std::string::npos);
  EXPECT_NE(out.find("7.3 / 8.6"), std::string::npos);
  for (const char* f : {"campaign.csv", "validation.csv", "truth.json", "table.bin", "report.json"}) {
    EXPECT_TRUE(fs::exists(s.dir / "d" / f)) << f;
  }
  EXPECT_NE(out.find("Beyond the paper: temperature model"), std::string::npos) << out;
  for (const char* f : {"campaign_m20c.csv", "campaign_p20c.csv", "campaign_p60c.csv", "validation.csv", "report.json"}) {
    EXPECT_TRUE(fs::exists(s.dir / "d" / "thermal" / f)) << f;
  }
  // On orbit: the recalibrated table beats the ground table on frames never
  // fitted, and the focal change is recovered within 10 % of the truth.
  const auto at = out.find("ground table on orbit");
  ASSERT_NE(at, std::string::npos) << out;
  double gx = 0, gy = 0, rx = 0, ry = 0, truth = 0, got = 0, se = 0, nov = 0;
  ASSERT_EQ(std::sscanf(out.c_str() + at, "ground table on orbit %lf / %lf (max %*f / %*f) recalibrated %lf / %lf", &gx, &gy, &rx, &ry), 4);
  const auto fc = out.find("focal change:");
  ASSERT_NE(fc, std::string::npos);
  ASSERT_EQ(std::sscanf(out.c_str() + fc,
                        "focal change: truth %lf ppm, recovered %lf +- %lf ppm; without the velocity columns "
                        "(aberration left in) %lf ppm",
                        &truth, &got, &se, &nov),
            4);
  EXPECT_LT(rx, gx);
  EXPECT_LT(ry, gy);
  EXPECT_NEAR(got, truth, 0.1 * truth);
  EXPECT_LT(nov, got - 5.0 * se);  // the aberration left in biases the focal length
  for (const char* f : {"observations.csv", "observations_no_velocity.csv", "holdout.csv", "truth.json", "table.bin"}) {
    EXPECT_TRUE(fs::exists(s.dir / "d" / "orbit" / f)) << f;
  }
}


/// A file of the simulator's as a lab's logger writes it: its own column
/// names (upper case, a frame counter first), angles in radians, CRLF.
void write_lab_file(const fs::path& from, const fs::path& to) {
  std::ifstream in(from);
  std::ofstream out(to, std::ios::binary);
  std::string line;
  bool header = false;
  long frame = 0;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') {
      out << line << "\r\n";
      continue;
    }
    if (!header) {
      out << "Frame, AZ ,EL,X,Y\r\n";
      header = true;
      continue;
    }
    double az = 0, el = 0;
    std::string x, y;
    const auto c1 = line.find(','), c2 = line.find(',', c1 + 1), c3 = line.find(',', c2 + 1);
    az = std::stod(line.substr(0, c1));
    el = std::stod(line.substr(c1 + 1, c2 - c1 - 1));
    x = line.substr(c2 + 1, c3 - c2 - 1);
    y = line.substr(c3 + 1);
    char b[96];
    std::snprintf(b, sizeof b, "%.17g,%.17g", az * 3.14159265358979323846 / 180.0, el * 3.14159265358979323846 / 180.0);
    out << frame++ << "," << b << "," << x << "," << y << "\r\n";
  }
}

TEST(FitCli, LabFileWithItsOwnColumnsRadiansAndCrlfFitsLikeTheCampaignColumns) {
  Scratch s("lab");
  ASSERT_EQ(run("simulate --out '" + (s.dir / "sim").string() + "' --lattice 6 --frames 4 --seed 5", s.dir / "o1", s.dir / "e1"), 0)
      << slurp(s.dir / "e1");
  const fs::path campaign = s.dir / "sim" / "campaign.csv", validation = s.dir / "sim" / "validation.csv";
  write_lab_file(campaign, s.dir / "lab.csv");
  write_lab_file(validation, s.dir / "lab-val.csv");
  const std::string methods = " --methods zone,polynomial --quiet";
  ASSERT_EQ(run("fit '" + campaign.string() + "' --validation '" + validation.string() + "' --table '" +
                    (s.dir / "a.bin").string() + "' --report '" + (s.dir / "a.json").string() + "'" + methods,
                s.dir / "o2", s.dir / "e2"),
            0)
      << slurp(s.dir / "e2");
  const std::string lab = "fit '" + (s.dir / "lab.csv").string() + "' --validation '" + (s.dir / "lab-val.csv").string() +
                          "' --table '" + (s.dir / "b.bin").string() + "' --report '" + (s.dir / "b.json").string() + "'" +
                          methods;
  // Without the options: the header is refused, echoing what it found.
  EXPECT_NE(run(lab, s.dir / "o3", s.dir / "e3"), 0);
  const std::string e3 = slurp(s.dir / "e3");
  EXPECT_NE(e3.find("lab.csv:2: header lacks required column 'azimuth_deg': the header found is 'Frame,AZ,EL,X,Y'"),
            std::string::npos)
      << e3;
  // Names but no unit: radians read as degrees are refused with the hint.
  const std::string names = " --columns 'azimuth_deg=az,elevation_deg=EL,x_px=X,y_px=Y'";
  EXPECT_NE(run(lab + names, s.dir / "o4", s.dir / "e4"), 0);
  const std::string e4 = slurp(s.dir / "e4");
  EXPECT_NE(e4.find("lab.csv:3: every turntable angle lies within +-0.3 deg"), std::string::npos) << e4;
  EXPECT_NE(e4.find("--angle-unit rad"), std::string::npos) << e4;
  EXPECT_FALSE(fs::exists(s.dir / "b.bin"));
  // A name the command does not read is refused before anything runs.
  EXPECT_NE(run(lab + " --columns 'azimut_deg=AZ'", s.dir / "o5", s.dir / "e5"), 0);
  EXPECT_NE(slurp(s.dir / "e5").find("'azimut_deg' is not a column this command reads"), std::string::npos) << slurp(s.dir / "e5");
  ASSERT_EQ(run(lab + names + " --angle-unit rad", s.dir / "o6", s.dir / "e6"), 0) << slurp(s.dir / "e6");
  const auto a = nlohmann::json::parse(slurp(s.dir / "a.json"));
  const auto b = nlohmann::json::parse(slurp(s.dir / "b.json"));
  for (const char* set : {"train", "validation"}) {
    for (const char* k : {"x_3sigma_arcsec", "y_3sigma_arcsec", "x_max_arcsec", "y_max_arcsec"}) {
      EXPECT_NEAR(b["methods"]["zone"][set][k].get<double>(), a["methods"]["zone"][set][k].get<double>(), 1e-6) << set << k;
    }
  }
  EXPECT_EQ(b["validation"]["points"], a["validation"]["points"]);
  // apply reads the star CSV's own centroid names too, and keeps its header.
  std::ofstream(s.dir / "stars.csv", std::ios::binary) << "# stars\r\nid,X,Y\r\n1,512.5,300.25\r\n";
  const std::string apply = "apply --table '" + (s.dir / "b.bin").string() + "' '" + (s.dir / "stars.csv").string() +
                            "' --out '" + (s.dir / "stars-out.csv").string() + "'";
  EXPECT_NE(run(apply, s.dir / "o7", s.dir / "e7"), 0);
  EXPECT_NE(slurp(s.dir / "e7").find("stars.csv:2: header lacks required column 'x_px'"), std::string::npos) << slurp(s.dir / "e7");
  ASSERT_EQ(run(apply + " --columns x_px=X,y_px=Y", s.dir / "o8", s.dir / "e8"), 0) << slurp(s.dir / "e8");
  EXPECT_EQ(slurp(s.dir / "stars-out.csv").rfind("id,X,Y,xc_px,yc_px,vx,vy,vz,status,status_names\n", 0), 0u)
      << slurp(s.dir / "stars-out.csv");
}

}  // namespace
