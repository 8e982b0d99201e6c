// What a calibration engineer gets from `fit`, `apply` and `inspect` besides
// the figures: a report traceable to its inputs and table, a choice of
// models with progress and honest labels, plots with their data, an OpenCV
// camera file, and an apply output that keeps the input's columns. Through
// the real CLI on the small simulated campaign of support/cli_contract.hpp.
#include <algorithm>
#include <cstdlib>
#include <regex>

#include "support/report_keys.hpp"
#include "starcal/common/crc32.hpp"
#include "starcal/ground/core/campaign.hpp"
#include "starcal/common/table_header.hpp"
#include "starcal/ground/io/csv_records.hpp"
#include "starcal/ground/table/report_trace.hpp"
#include "starcal/ground/io/sha256.hpp"
#include "starcal/ground/io/status_names.hpp"
#include "starcal/ground/io/svg_plot.hpp"
#include "support/cli_contract.hpp"

namespace {

using namespace starcal::badinput;
namespace g = starcal::ground;

// ---- SHA-256, CRC text, input facts ------------------------------------------

TEST(Sha256, KnownVectors) {
  EXPECT_EQ(g::sha256_hex(std::string_view("")), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  EXPECT_EQ(g::sha256_hex(std::string_view("abc")), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  EXPECT_EQ(g::sha256_hex(std::string_view("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq")),
            "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
  // One million 'a', fed in uneven pieces (crosses every block boundary case).
  g::Sha256 h;
  const std::string piece(997, 'a');
  std::size_t left = 1000000;
  while (left > 0) {
    const std::size_t n = std::min(left, piece.size());
    h.update(std::string_view(piece.data(), n));
    left -= n;
  }
  EXPECT_EQ(h.hex_digest(), "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0");
}

TEST(Sha256, AgreesWithSha256sumWhenPresent) {
  TempDir d("sha");
  std::string text;
  for (int k = 0; k < 5000; ++k) text += std::to_string(k * 7919 % 1000) + (k % 13 ? "," : "\n");
  write_text(d / "f.csv", text);
  const std::string cmd = "command -v sha256sum >/dev/null && sha256sum " + quote(d / "f.csv") + " > " + quote(d / "sum");
  if (std::system(cmd.c_str()) != 0) GTEST_SKIP() << "no sha256sum";
  EXPECT_EQ(read_text(d / "sum").substr(0, 64), g::sha256_hex(std::string_view(text)));
}

TEST(InputFacts, CountsDataRowsNotCommentsBlankLinesOrHeader) {
  TempDir d("facts");
  write_text(d / "c.csv", "\xEF\xBB\xBF# comment\n\n  # indented comment\nazimuth_deg,elevation_deg,x_px,y_px\r\n1,2,3,4\r\n\r\n5,6,7,8\n9,10,11,12");
  const auto f = g::input_file_facts(d / "c.csv");
  EXPECT_EQ(f.rows, 3u);
  EXPECT_EQ(f.sha256, g::sha256_hex(std::string_view(read_text(d / "c.csv"))));
  EXPECT_EQ(g::crc32_hex(0x0000ABCDu), "0000abcd");
  EXPECT_EQ(g::crc32_hex(0xDEADBEEFu), "deadbeef");
  EXPECT_THROW(g::input_file_facts(d / "missing.csv"), std::runtime_error);
}

// ---- turntable angles ----------------------------------------------------------

TEST(TurntableAngles, AreReadModulo360IntoMinus180To180) {
  std::string plain = "azimuth_deg,elevation_deg,x_px,y_px\n", wrapped = plain;
  const double az[] = {-1, 0, 1, 180}, az_written[] = {359, 0, 361, -180};
  for (int i = 0; i < 4; ++i) {
    for (int e = -1; e <= 1; ++e) {
      for (int k = 0; k < 2; ++k) {
        const std::string xy = "," + std::to_string(500 + 50 * i + 0.01 * k) + "," + std::to_string(500 + 50 * e) + "\n";
        plain += std::to_string(az[i]) + "," + std::to_string(e) + xy;
        wrapped += std::to_string(az_written[i]) + "," + std::to_string(e + (e == 1 ? 360 : 0)) + xy;
      }
    }
  }
  const auto a = starcal::ground::parse_campaign_csv_text(plain, "plain.csv");
  const auto b = starcal::ground::parse_campaign_csv_text(wrapped, "wrapped.csv");
  EXPECT_EQ(b.azimuths_deg, a.azimuths_deg);
  EXPECT_EQ(b.elevations_deg, a.elevations_deg);
  EXPECT_EQ(b.azimuths_deg.back(), 180.0);  // -180 is read as 180
  EXPECT_EQ(b.present_count(), a.present_count());
}

// ---- status names --------------------------------------------------------------

TEST(StatusNames, FromTheSharedTable) {
  EXPECT_EQ(g::star_status_names(0), "ok");
  EXPECT_EQ(g::star_status_names(starcal::common::kStarExtrapolated | starcal::common::kStarFlaggedCell),
            "extrapolated|flagged_cell");
  EXPECT_EQ(g::star_status_names(starcal::common::kStarOffDetector), "off_detector");
  EXPECT_EQ(g::star_status_names(starcal::common::kStarNumericalFault), "numerical_fault");
  // All eight bits of the status byte now have names (bit 7: reference_temperature).
  EXPECT_EQ(g::star_status_names(128), "reference_temperature");
  EXPECT_EQ(g::star_status_names(64 | 128), "temperature_outside_calibration|reference_temperature");
  starcal::common::StarStatus all = 0;
  for (const auto& b : starcal::common::kStarStatusBits) {
    EXPECT_EQ(g::star_status_names(b.bit), b.name);
    EXPECT_EQ(all & b.bit, 0) << "two names for one bit";
    all = static_cast<starcal::common::StarStatus>(all | b.bit);
  }
}

// ---- CSV records ---------------------------------------------------------------

TEST(CsvRecords, QuotedFieldsRoundTrip) {
  const std::string text = "id,note,x_px,y_px\n7,\"a, b\",1.5,2\n8,\"say \"\"hi\"\"\",3,4\n9,plain,5,6\n";
  const auto rec = g::read_csv_records_text(text, "t.csv");
  ASSERT_EQ(rec.rows.size(), 3u);
  EXPECT_EQ(rec.rows[0][1], "a, b");
  EXPECT_EQ(rec.rows[1][1], "say \"hi\"");
  std::string back;
  for (const auto& h : rec.header) back += (back.empty() ? "" : ",") + g::csv_field(h);
  back += "\n";
  for (const auto& row : rec.rows) {
    for (std::size_t c = 0; c < row.size(); ++c) back += (c ? "," : "") + g::csv_field(row[c]);
    back += "\n";
  }
  EXPECT_EQ(back, text);
  const std::string_view cols[] = {"x_px", "y_px"};
  const auto num = g::numeric_columns(rec, cols);
  EXPECT_EQ(num.columns[0][0], 1.5);
  EXPECT_EQ(num.line_numbers[2], 4u);
}

TEST(CsvRecords, UnclosedQuoteNamesTheLine) {
  try {
    g::read_csv_records_text("a,b\n1,2\n\"open,3\n", "q.csv");
    FAIL() << "accepted an unclosed quote";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("q.csv:3:"), std::string::npos) << e.what();
  }
}

// ---- plots ---------------------------------------------------------------------

TEST(SvgPlot, ArrowsAreClippedToThePlotArea) {
  g::SvgPlot p(400, 300, "t");
  p.set_axes(0, 10, 0, 10, "x", "y");
  p.arrow(5, 5, 100, 0, "#123456");   // leaves through the right edge: no head
  p.arrow(-50, 5, 1, 0, "#654321");   // wholly outside: nothing
  const std::string s = p.str();
  const std::regex line("<line x1=\"([-0-9.]+)\" y1=\"[-0-9.]+\" x2=\"([-0-9.]+)\" y2=\"[-0-9.]+\" stroke=\"#123456\"");
  std::smatch m;
  ASSERT_TRUE(std::regex_search(s, m, line)) << s;
  EXPECT_LE(std::stod(m[2].str()), 400.0 - 20.0 + 1e-9);  // the frame's right edge
  EXPECT_EQ(s.find("fill=\"#123456\""), std::string::npos) << "head drawn outside the frame";
  EXPECT_EQ(s.find("#654321"), std::string::npos);
  EXPECT_NE(s.find("clip-path=\"url(#plot-area)\""), std::string::npos);
}

TEST(SvgPlot, LegendOnlyForWhatIsDrawn) {
  g::SvgPlot p(400, 300, "t");
  p.set_axes(0, 10, 0, 10, "x", "y");
  p.dot(1, 1, 2, "#aa0000");
  p.legend("drawn thing", "#aa0000");
  p.legend("absent thing", "#00bb00");
  const std::string s = p.str();
  EXPECT_NE(s.find("drawn thing"), std::string::npos);
  EXPECT_EQ(s.find("absent thing"), std::string::npos);
}

// ---- the CLI -------------------------------------------------------------------

// One fit with a validation set and the OpenCV export, shared by the tests below.
struct ValidatedFit {
  TempDir dir{"user-outputs"};
  RunResult run;
  nlohmann::json report;
};

const ValidatedFit& validated_fit() {
  static ValidatedFit* f = [] {
    auto* v = new ValidatedFit;
    const auto& b = fit_baseline();
    if (!b.ok) return v;
    v->run = run_cli("fit " + quote(b.dir / "sim" / "campaign.csv") + " --validation " +
                         quote(b.dir / "sim" / "validation.csv") + " --table " + quote(v->dir / "t.bin") +
                         " --report " + quote(v->dir / "r.json") + " --export-opencv " + quote(v->dir / "camera.yml") +
                         " --scalar f32",
                     v->dir.path());
    if (v->run.status == 0) v->report = nlohmann::json::parse(read_text(v->dir / "r.json"));
    return v;
  }();
  return *f;
}

TEST(Report, TracesItsInputsAndTable) {
  const auto& f = validated_fit();
  ASSERT_EQ(f.run.status, 0) << f.run.all();
  const auto& j = f.report;
  EXPECT_EQ(j.at("schema_version"), g::kReportSchemaVersion);
  EXPECT_EQ(j.at("starcal_version"), std::string(g::starcal_version()));
  const RunResult ver = run_cli("--version", f.dir.path());
  EXPECT_NE(ver.output.find(j.at("starcal_version").get<std::string>()), std::string::npos) << ver.all();
  ASSERT_TRUE(j.at("command_line").is_array());
  EXPECT_NE(j.at("command_line").dump().find("--export-opencv"), std::string::npos);
  EXPECT_TRUE(std::regex_match(j.at("created_utc").get<std::string>(),
                               std::regex("[0-9]{4}-[0-9]{2}-[0-9]{2}T[0-9]{2}:[0-9]{2}:[0-9]{2}Z")));
  const auto& in = j.at("inputs");
  ASSERT_EQ(in.size(), 2u);
  const auto& b = fit_baseline();
  EXPECT_EQ(in[0].at("path"), (b.dir / "sim" / "campaign.csv").string());
  EXPECT_EQ(in[0].at("rows"), b.rows.size());
  EXPECT_EQ(in[0].at("sha256"), g::sha256_hex(std::string_view(read_text(b.dir / "sim" / "campaign.csv"))));
  EXPECT_EQ(in[1].at("rows"), 25u);
  // The table: its CRC as stored in it, as inspect prints it.
  const auto bytes = read_bytes(f.dir / "t.bin");
  starcal::common::TableHeader h;
  ASSERT_EQ(starcal::common::parse_table_header(bytes.data(), bytes.size(), h), starcal::common::TableStatus::kOk);
  const auto& t = j.at("table");
  EXPECT_EQ(t.at("path"), (f.dir / "t.bin").string());
  EXPECT_EQ(t.at("bytes"), bytes.size());
  EXPECT_EQ(t.at("scalar"), "f32");
  EXPECT_EQ(t.at("crc32"), g::crc32_hex(h.stored_crc));
  EXPECT_TRUE(std::regex_match(t.at("crc32").get<std::string>(), std::regex("[0-9a-f]{8}")));
  const RunResult text = run_cli("inspect " + quote(f.dir / "t.bin"), f.dir.path());
  EXPECT_NE(text.output.find(t.at("crc32").get<std::string>() + " stored"), std::string::npos) << text.output;
  const RunResult js = run_cli("inspect --json " + quote(f.dir / "t.bin"), f.dir.path());
  ASSERT_EQ(js.status, 0) << js.all();
  const auto ij = nlohmann::json::parse(js.output);
  for (const char* k : {"path", "bytes", "scalar", "crc32"}) EXPECT_EQ(ij.at(k), t.at(k)) << k;
  EXPECT_EQ(ij.at("verdict"), "ok");
  EXPECT_EQ(ij.at("mesh").at("nx"), 6);
}

TEST(Report, OpenCvCameraFileAndItsFigures) {
  const auto& f = validated_fit();
  ASSERT_EQ(f.run.status, 0) << f.run.all();
  // Every OpenCV model is a candidate; the file holds the chosen one.
  const auto& cv = f.report.at("opencv_camera");
  ASSERT_EQ(cv.at("candidates").size(), 4u);
  double best = 1e300;
  for (const auto& c : cv.at("candidates")) best = std::min(best, c.at("held_out_arcsec").get<double>());
  int fewest = 0;
  for (const auto& c : cv.at("candidates")) {
    const std::string name = c.at("method");
    EXPECT_EQ(name, "opencv" + std::to_string(c.at("coefficients").get<int>()));
    const auto& m = f.report.at("methods").at(name);
    for (const char* set : {"train", "validation"}) {
      EXPECT_TRUE(m.at(set).at("x_3sigma_arcsec").is_number()) << name << " " << set;
      EXPECT_TRUE(m.at(set).at("y_3sigma_arcsec").is_number()) << name << " " << set;
    }
    EXPECT_EQ(m.at("validation").at("points"), 25);
    const auto& v = m.at("validation");
    EXPECT_DOUBLE_EQ(c.at("held_out_arcsec").get<double>(),
                     v.at("x_3sigma_arcsec").get<double>() + v.at("y_3sigma_arcsec").get<double>());
    EXPECT_EQ(c.at("validation").at("x_max_arcsec"), v.at("x_max_arcsec")) << "the max beside the 3 sigma";
    const bool within = c.at("held_out_arcsec").get<double>() <= 1.1 * best;
    EXPECT_EQ(c.at("within_tolerance").get<bool>(), within) << name;
    if (within && fewest == 0) fewest = c.at("coefficients").get<int>();
  }
  EXPECT_EQ(cv.at("model"), fewest) << "the fewest coefficients within 10 % of the best";
  EXPECT_EQ(cv.at("coefficients"), fewest);
  EXPECT_EQ(cv.at("chosen_by"), "held_out");
  EXPECT_NE(f.run.output.find("OpenCV camera: opencv" + std::to_string(fewest)), std::string::npos) << f.run.output;
  const std::string yml = read_text(f.dir / "camera.yml");
  EXPECT_EQ(yml.rfind("%YAML:1.0\n", 0), 0u);
  for (const std::string k : {std::string("camera_matrix: !!opencv-matrix"), std::string("distortion_coefficients: !!opencv-matrix"),
                              "cols: " + std::to_string(fewest), std::string("image_width: 1024"),
                              std::string("image_height: 1024")}) {
    EXPECT_NE(yml.find(k), std::string::npos) << k;
  }
  EXPECT_EQ(f.report.at("opencv_camera").at("path"), (f.dir / "camera.yml").string());
}

TEST(Report, OpenCvModelOnRequestIsTheOnlyOneFittedAndOthersAreRefused) {
  const auto& b = fit_baseline();
  ASSERT_TRUE(b.ok) << b.why;
  TempDir d("opencv-model");
  const std::string io = quote(b.dir / "sim" / "campaign.csv") + " --validation " + quote(b.dir / "sim" / "validation.csv") +
                         " --table " + quote(d / "t.bin") + " --report " + quote(d / "r.json") + " --methods zone --quiet";
  for (int n : {8, 12}) {
    const RunResult r = run_cli("fit " + io + " --export-opencv " + quote(d / "c.yml") + " --opencv-model " + std::to_string(n),
                                d.path());
    ASSERT_EQ(r.status, 0) << r.all();
    const auto j = nlohmann::json::parse(read_text(d / "r.json"));
    const auto& cv = j.at("opencv_camera");
    EXPECT_EQ(cv.at("model"), n);
    EXPECT_EQ(cv.at("chosen_by"), "requested");
    ASSERT_EQ(cv.at("candidates").size(), 1u);
    EXPECT_TRUE(j.at("methods").contains("opencv" + std::to_string(n)));
    EXPECT_FALSE(j.at("methods").contains("opencv14"));
    EXPECT_NE(read_text(d / "c.yml").find("cols: " + std::to_string(n)), std::string::npos);
    EXPECT_EQ(r.output.find("OpenCV camera is degenerate") != std::string::npos, cv.at("degenerate").get<bool>());
  }
  fs::remove(d / "t.bin");
  RunResult r = run_cli("fit " + io + " --export-opencv " + quote(d / "c2.yml") + " --opencv-model 7", d.path());
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.all().find("--opencv-model"), std::string::npos) << r.all();
  r = run_cli("fit " + io + " --opencv-model 5", d.path());
  EXPECT_NE(r.status, 0) << "needs --export-opencv";
  EXPECT_NE(r.all().find("--export-opencv"), std::string::npos) << r.all();
  EXPECT_FALSE(fs::exists(d / "c2.yml"));
  EXPECT_FALSE(fs::exists(d / "t.bin"));
}

TEST(Report, PlotsComeWithTheirDataAndTheDistortionMap) {
  const auto& f = validated_fit();
  ASSERT_EQ(f.run.status, 0) << f.run.all();
  const fs::path plots = f.dir / "r-plots";
  ASSERT_TRUE(fs::exists(plots / "distortion.svg"));
  std::size_t svgs = 0;
  for (const auto& e : fs::directory_iterator(plots)) {
    if (e.path().extension() != ".svg") continue;
    ++svgs;
    fs::path csv = e.path();
    csv.replace_extension(".csv");
    ASSERT_TRUE(fs::exists(csv)) << csv;
    const auto rec = g::read_csv_records(csv);
    EXPECT_FALSE(rec.rows.empty()) << csv;
  }
  EXPECT_GE(svgs, 5u);  // distortion, boundary jump, >= 3 models
  const auto rec = g::read_csv_records(plots / "distortion.csv");
  EXPECT_EQ(rec.rows.size(), 36u);  // every node of the 6 x 6 lattice
  EXPECT_EQ(read_text(plots / "zone-residuals.svg").find("synthesised node"), std::string::npos)
      << "legend names synthesised nodes, but the campaign has none";
}

TEST(FitMethods, ChosenListRunsZoneAndPolynomialAlwaysAndRefusesUnknownNames) {
  const auto& b = fit_baseline();
  ASSERT_TRUE(b.ok) << b.why;
  TempDir d("methods");
  const std::string io = quote(b.dir / "sim" / "campaign.csv") + " --validation " + quote(b.dir / "sim" / "validation.csv") +
                         " --table " + quote(d / "t.bin") + " --report " + quote(d / "r.json");
  RunResult r = run_cli("fit " + io + " --methods radial", d.path());
  ASSERT_EQ(r.status, 0) << r.all();
  auto j = nlohmann::json::parse(read_text(d / "r.json"));
  std::vector<std::string> names;
  for (auto it = j.at("methods").begin(); it != j.at("methods").end(); ++it) names.push_back(it.key());
  EXPECT_EQ(joined(names), joined({"polynomial", "radial", "zone"}));
  r = run_cli("fit " + io + " --methods zone,bogus", d.path());
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.all().find("bogus"), std::string::npos) << r.all();
  EXPECT_NE(r.all().find("neural_net"), std::string::npos) << "the message lists the known names: " << r.all();
}

TEST(FitMethods, CrossValidationIsLabelledAndTheNetUsesFolds) {
  const auto& b = fit_baseline();
  ASSERT_TRUE(b.ok) << b.why;
  const auto& m = b.report.at("methods");
  EXPECT_EQ(m.at("zone").at("validation").at("scheme"), "leave_one_node_out");
  EXPECT_EQ(m.at("neural_net").at("validation").at("scheme"), "10_fold");
  EXPECT_EQ(m.at("radial").at("validation").at("scheme"), "10_fold");
  EXPECT_EQ(m.at("polynomial").at("validation").at("scheme"), "leave_one_node_out");
  TempDir d("cvlabel");
  const RunResult r = run_cli("fit " + quote(b.dir / "sim" / "campaign.csv") + " --table " + quote(d / "t.bin") +
                                  " --report " + quote(d / "r.json") + " --methods zone --quiet",
                              d.path());
  ASSERT_EQ(r.status, 0) << r.all();
  EXPECT_NE(r.output.find("leave-one-out"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("pessimistic for zone division"), std::string::npos) << r.output;
  EXPECT_EQ(r.errors, "") << "--quiet printed on stderr";
}

// ---- apply ---------------------------------------------------------------------

TEST(Apply, KeepsEveryInputColumnAndAddsTheCorrectedCentroid) {
  const auto& f = validated_fit();
  ASSERT_EQ(f.run.status, 0) << f.run.all();
  TempDir d("apply-cols");
  std::string in = "# stars of one frame\nid,time_s,x_px,note,y_px\n";
  const double xs[] = {512.3, 100.0, 1020.0, -3.0};
  const double ys[] = {500.1, 900.5, 3.0, 512.0};
  const char* notes[] = {"plain", "\"a, b\"", "\"say \"\"hi\"\"\"", "left of the detector"};
  for (int k = 0; k < 4; ++k) {
    in += "S" + std::to_string(k) + ",12.5," + std::to_string(xs[k]) + "," + notes[k] + "," + std::to_string(ys[k]) + "\n";
  }
  write_text(d / "in.csv", in);
  const RunResult r = run_cli("apply --table " + quote(f.dir / "t.bin") + " " + quote(d / "in.csv") + " --out " +
                                  quote(d / "out.csv") + " --scalar f64",
                              d.path());
  ASSERT_EQ(r.status, 0) << r.all();
  const auto out = g::read_csv_records(d / "out.csv");
  EXPECT_EQ(joined(out.header), joined({"id", "time_s", "x_px", "note", "y_px", "xc_px", "yc_px", "vx", "vy", "vz",
                                        "status", "status_names"}));
  const auto src = g::read_csv_records(d / "in.csv");
  ASSERT_EQ(out.rows.size(), 4u);
  // The table stores f, x0, y0 in float (--scalar f32): the vector follows those.
  const auto& intr = f.report.at("intrinsics");
  const double f_px = intr.at("f_px"), x0 = intr.at("x0_px"), y0 = intr.at("y0_px");
  for (std::size_t k = 0; k < 4; ++k) {
    for (std::size_t c = 0; c < 5; ++c) EXPECT_EQ(out.rows[k][c], src.rows[k][c]) << "row " << k << " column " << c;
    const double xc = std::stod(out.rows[k][5]), yc = std::stod(out.rows[k][6]);
    const double vx = std::stod(out.rows[k][7]), vy = std::stod(out.rows[k][8]), vz = std::stod(out.rows[k][9]);
    // The star vector is the one of the corrected centroid (L = normalize(-(x'-x0), -(y'-y0), f)).
    const double n = std::sqrt((xc - x0) * (xc - x0) + (yc - y0) * (yc - y0) + f_px * f_px);
    EXPECT_NEAR(vx, -(xc - x0) / n, 1e-6) << k;
    EXPECT_NEAR(vy, -(yc - y0) / n, 1e-6) << k;
    EXPECT_NEAR(vz, f_px / n, 1e-6) << k;
    EXPECT_LT(std::hypot(xc - xs[k], yc - ys[k]), 20.0) << "a correction of more than 20 px";
    const int status = std::stoi(out.rows[k][10]);
    EXPECT_EQ(out.rows[k][11], g::star_status_names(static_cast<starcal::common::StarStatus>(status)));
  }
  EXPECT_EQ(out.rows[0][11], "ok");
  EXPECT_NE(out.rows[3][11].find("off_detector"), std::string::npos);
  // Quoted fields are written back quoted: the file reads back the same.
  EXPECT_NE(read_text(d / "out.csv").find(",\"a, b\","), std::string::npos);
}

TEST(Apply, AColumnAlreadyInTheInputIsNotRepeated) {
  const auto& f = validated_fit();
  ASSERT_EQ(f.run.status, 0) << f.run.all();
  TempDir d("apply-again");
  write_text(d / "in.csv", "x_px,y_px,status\n500,500,99\n");
  RunResult r = run_cli("apply --table " + quote(f.dir / "t.bin") + " " + quote(d / "in.csv") + " --out " +
                            quote(d / "a.csv"),
                        d.path());
  ASSERT_EQ(r.status, 0) << r.all();
  auto out = g::read_csv_records(d / "a.csv");
  EXPECT_EQ(joined(out.header), joined({"x_px", "y_px", "status", "xc_px", "yc_px", "vx", "vy", "vz", "status_names"}));
  EXPECT_EQ(out.rows[0][2], "0");
  // Applying to an apply output keeps its shape.
  r = run_cli("apply --table " + quote(f.dir / "t.bin") + " " + quote(d / "a.csv") + " --out " + quote(d / "b.csv"),
              d.path());
  ASSERT_EQ(r.status, 0) << r.all();
  EXPECT_EQ(read_text(d / "b.csv"), read_text(d / "a.csv"));
}

// ---- the docs ----------------------------------------------------------------

fs::path source_root() { return fs::path(STARCAL_SOURCE_DIR); }


TEST(Docs, EveryReportKeyIsDocumented) {
  const auto& f = validated_fit();
  ASSERT_EQ(f.run.status, 0) << f.run.all();
  const std::string doc = read_text(source_root() / "docs" / "conventions.md");
  ASSERT_FALSE(doc.empty());
  std::vector<std::string> paths;
  starcal::test::key_paths(f.report, "", paths);
  starcal::test::key_paths(fit_baseline().report, "", paths);  // the cross-validated form
  std::sort(paths.begin(), paths.end());
  paths.erase(std::unique(paths.begin(), paths.end()), paths.end());
  EXPECT_GT(paths.size(), 60u);
  for (const auto& p : paths) {
    const bool empty_list = p.size() > 2 && p.compare(p.size() - 2, 2, "[]") == 0;
    EXPECT_NE(doc.find("`" + p + (empty_list ? "" : "`")), std::string::npos) << "docs/conventions.md lacks `" << p << "`";
  }
}

TEST(Docs, EveryStatusBitIsDocumentedWithItsValue) {
  const std::string doc = read_text(source_root() / "docs" / "conventions.md");
  for (const auto& b : starcal::common::kStarStatusBits) {
    EXPECT_NE(doc.find("| " + std::to_string(b.bit) + " | `" + b.name + "` |"), std::string::npos) << b.name;
  }
  for (int s = 0; s < static_cast<int>(starcal::common::kTableStatusCount); ++s) {
    const char* name = starcal::common::table_status_name(static_cast<starcal::common::TableStatus>(s));
    EXPECT_NE(doc.find("| " + std::to_string(s) + " | `" + name + "` |"), std::string::npos) << name;
  }
}

// The repository stands alone: its docs point at nothing outside it.
TEST(Docs, NoPointerOutsideTheRepository) {
  std::vector<fs::path> files{source_root() / "README.md"};
  for (const auto& e : fs::directory_iterator(source_root() / "docs")) {
    if (e.path().extension() == ".md") files.push_back(e.path());
  }
  const std::regex outside(R"(\.\./shared|/work/|\bSPEC\b|\bseed (§|eq|Table|Fig|section|ref)|\bseed's|\(seed\)|issue [0-9]|issues? show|engineer [A-Z]\b)");
  for (const auto& f : files) {
    std::string text = read_text(f);
    // Generated tables are checked through their generators.
    const std::regex generated(R"(<!-- ([a-z-]+):begin -->[\s\S]*?<!-- \1:end -->)");
    text = std::regex_replace(text, generated, "");
    std::size_t line = 1;
    for (const auto& l : lines_of(text)) {
      std::smatch m;
      EXPECT_FALSE(std::regex_search(l, m, outside)) << f.filename().string() << ": '" << m.str() << "' in: " << l;
      ++line;
    }
  }
}

}  // namespace
