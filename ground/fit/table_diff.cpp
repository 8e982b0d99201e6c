#include "starcal/ground/fit/table_diff.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <stdexcept>

#include <Eigen/Geometry>

#include "starcal/ground/core/geometry.hpp"
#include "starcal/ground/fit/fit_report.hpp"
#include "starcal/ground/fit/table_scoring.hpp"
#include "starcal/ground/io/atomic_file.hpp"
#include "starcal/ground/io/svg_plot.hpp"
#include "starcal/ground/table/report_trace.hpp"
#include "starcal/ground/table/table_report.hpp"
#include "starcal/ground/table/table_vectors.hpp"

namespace starcal::ground {

namespace {

TableVectors::Star star_at(const TableVectors& t, const DiffOptions& o, double x, double y) {
  return o.has_temperature ? t.star(x, y, o.temperature_c) : t.star(x, y);
}

/// Refuses tables of different detectors (their fields are not the same pixels).
void check_same_detector(const DiffOptions& o, const TableVectors& a, const TableVectors& b) {
  if (a.detector_width() != b.detector_width() || a.detector_height() != b.detector_height()) {
    throw std::runtime_error(o.b.string() + ": a table of a " + std::to_string(b.detector_width()) + " x " +
                             std::to_string(b.detector_height()) + " px detector, but " + o.a.string() + " is of " +
                             std::to_string(a.detector_width()) + " x " + std::to_string(a.detector_height()) +
                             " px: tables of different detectors are not compared");
  }
}

/// Both tables' vectors at the centres of a grid x grid tiling of the detector.
void field_vectors(const DiffOptions& o, const TableVectors& a, const TableVectors& b, std::vector<Eigen::Vector3d>& va,
                   std::vector<Eigen::Vector3d>& vb, std::vector<Eigen::Vector2d>& pixels) {
  const double w = a.detector_width(), h = a.detector_height();
  for (int j = 0; j < o.grid; ++j) {
    for (int i = 0; i < o.grid; ++i) {
      const double x = (i + 0.5) * w / o.grid - 0.5, y = (j + 0.5) * h / o.grid - 0.5;
      const TableVectors::Star sa = star_at(a, o, x, y), sb = star_at(b, o, x, y);
      if (sa.v.isZero() || sb.v.isZero()) continue;  // no vector (a table that refuses the point)
      va.push_back(sa.v);
      vb.push_back(sb.v);
      pixels.emplace_back(x, y);
    }
  }
}

void compare(const std::vector<Eigen::Vector3d>& va, const std::vector<Eigen::Vector3d>& vb, DiffResult& r,
             std::vector<Eigen::Vector2d>& e) {
  const Eigen::Matrix3d rot = best_rotation(vb, va);
  const Eigen::AngleAxisd aa(rot);
  r.rotation_angle_arcsec = aa.angle() * kArcsecPerRad;
  r.rotation_axis = aa.axis();
  double ss = 0.0;
  for (std::size_t k = 0; k < va.size(); ++k) {
    const Eigen::Vector3d b = rot * vb[k];
    e.push_back(angle_error(va[k], b));
    const double ang = std::atan2(va[k].cross(b).norm(), va[k].dot(b)) * kArcsecPerRad;
    ss += ang * ang;
    r.total_max_arcsec = std::max(r.total_max_arcsec, ang);
  }
  r.points = va.size();
  r.axes = three_sigma(e);
  r.total_3sigma_arcsec = 3.0 * std::sqrt(ss / static_cast<double>(va.size()));
}

nlohmann::json diff_report(const DiffOptions& o, const DiffResult& r, const std::vector<std::uint8_t>& a,
                           const std::vector<std::uint8_t>& b) {
  nlohmann::json j;
  j["schema_version"] = kReportSchemaVersion;
  j["starcal_version"] = std::string(starcal_version());
  j["generator"] = "starcal diff " + std::string(starcal_version());
  j["command_line"] = o.command_line;
  j["created_utc"] = utc_now_iso8601();
  j["table_a"] = table_facts_json(o.a.string(), a);
  j["table_b"] = table_facts_json(o.b.string(), b);
  j["grid"] = {{"per_side", o.grid}, {"points", r.points},
               {"temperature_c", o.has_temperature ? nlohmann::json(o.temperature_c) : nlohmann::json(nullptr)}};
  const Eigen::Vector3d rv = r.rotation_axis * r.rotation_angle_arcsec;
  j["rotation"] = {{"angle_arcsec", r.rotation_angle_arcsec},
                   {"axis", {r.rotation_axis.x(), r.rotation_axis.y(), r.rotation_axis.z()}},
                   {"vector_arcsec", {{"x", rv.x()}, {"y", rv.y()}, {"z", rv.z()}}}};
  j["difference"] = figures_json(r.axes);
  j["difference"]["total_3sigma_arcsec"] = r.total_3sigma_arcsec;
  j["difference"]["total_max_arcsec"] = r.total_max_arcsec;
  return j;
}

std::string csv_number(double v) {
  char b[40];
  std::snprintf(b, sizeof b, "%.9g", v);
  return b;
}

/// The difference at each grid centroid as arrows (ΔLy along x, ΔLx along
/// y, scaled so that the largest is about one grid step), and as CSV.
std::map<std::string, std::string> diff_plots(const DiffOptions& o, const DiffResult& r, const TableVectors& a,
                                              const std::vector<Eigen::Vector2d>& pixels,
                                              const std::vector<Eigen::Vector2d>& e) {
  const double w = a.detector_width(), h = a.detector_height();
  const double step = w / o.grid, largest = std::max(r.total_max_arcsec, 1e-9);
  const double scale = step / largest;  // px per arcsec
  SvgPlot p(760, 800, "difference of the star vectors, " + o.b.filename().string() + " against " + o.a.filename().string());
  char b[240];
  std::snprintf(b, sizeof b, "rotation removed %.3f\"; 3 sigma x/y %.4f / %.4f\" (max %.4f / %.4f); 1 arcsec = %.3g px",
                r.rotation_angle_arcsec, r.axes.x_3sigma_arcsec, r.axes.y_3sigma_arcsec, r.axes.x_max_arcsec,
                r.axes.y_max_arcsec, scale);
  p.note(b);
  p.set_axes(-0.5, w - 0.5, -0.5, h - 0.5, "x (px)", "y (px, down)", true);
  std::string csv = "x_px,y_px,error_x_arcsec,error_y_arcsec\n";
  for (std::size_t k = 0; k < pixels.size(); ++k) {
    const Eigen::Vector2d d = e[k] * kArcsecPerRad;
    p.arrow(pixels[k].x(), pixels[k].y(), -d.y() * scale, -d.x() * scale, "#bf5f1f");
    csv += csv_number(pixels[k].x()) + "," + csv_number(pixels[k].y()) + "," + csv_number(d.x()) + "," +
           csv_number(d.y()) + "\n";
  }
  p.legend("difference (B rotated onto A)", "#bf5f1f");
  return {{"diff.svg", p.str()}, {"diff.csv", csv}};
}

std::string diff_summary(const DiffOptions& o, const DiffResult& r) {
  char b[512];
  std::string s;
  std::snprintf(b, sizeof b, "%s against %s: %zu centroids (%d x %d grid over the detector)\n", o.b.string().c_str(),
                o.a.string().c_str(), r.points, o.grid, o.grid);
  s += b;
  std::snprintf(b, sizeof b, "common rotation removed: %.3f arcsec about (%.4f, %.4f, %.4f)\n", r.rotation_angle_arcsec,
                r.rotation_axis.x(), r.rotation_axis.y(), r.rotation_axis.z());
  s += b;
  std::snprintf(b, sizeof b,
                "difference 3 sigma x / y: %.4f / %.4f arcsec (max %.4f / %.4f); total (angle) 3 sigma %.4f arcsec "
                "(max %.4f)\n",
                r.axes.x_3sigma_arcsec, r.axes.y_3sigma_arcsec, r.axes.x_max_arcsec, r.axes.y_max_arcsec,
                r.total_3sigma_arcsec, r.total_max_arcsec);
  return s + b;
}

}  // namespace

DiffResult run_diff_command(const DiffOptions& o) {
  if (o.grid < 2 || o.grid > 4096) throw std::invalid_argument("diff: --grid must be 2 to 4096");
  std::vector<FileRole> inputs{{o.a, "table A"}, {o.b, "table B"}};
  std::vector<FileRole> outputs;
  if (!o.report.empty()) outputs.push_back({o.report, "report"});
  check_output_paths(inputs, outputs);
  if (!o.plots.empty()) check_output_folder({o.plots, "plot folder"});
  const std::vector<std::uint8_t> bytes_a = read_table_file(o.a), bytes_b = read_table_file(o.b);
  const TableVectors a(bytes_a, o.a.string()), b(bytes_b, o.b.string());
  check_same_detector(o, a, b);
  std::vector<Eigen::Vector3d> va, vb;
  std::vector<Eigen::Vector2d> pixels, errors;
  field_vectors(o, a, b, va, vb, pixels);
  if (va.size() < 3) throw std::runtime_error(o.a.string() + ": fewer than 3 centroids of the field give a star vector");
  DiffResult r;
  compare(va, vb, r, errors);
  r.report = diff_report(o, r, bytes_a, bytes_b);
  r.summary = diff_summary(o, r);
  const auto plots = o.plots.empty() ? std::map<std::string, std::string>{} : diff_plots(o, r, a, pixels, errors);
  r.written = write_report_and_plots(inputs, o.report,
                                     r.report.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) + "\n", o.plots,
                                     plots);
  return r;
}

}  // namespace starcal::ground
