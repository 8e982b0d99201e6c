// The recalibration's plots (recal_report.hpp): held-out residuals over the
// detector and against the field radius, before and after, each with its
// data as CSV beside it.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "starcal/ground/io/svg_plot.hpp"
#include "starcal/ground/recal/recal_report.hpp"

namespace starcal::ground {

namespace {

constexpr const char* kBefore = "#d62728";
constexpr const char* kAfter = "#1f77b4";

std::string num(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

/// The held-out points before and after, matched by row (same order).
struct Pair {
  long long frame;
  double x, y, r, bx, by, ax, ay;  // px; ΔLx, ΔLy arcsec
};

std::vector<Pair> pairs(const RecalibrationResult& r) {
  std::vector<Pair> out;
  const auto& b = r.holdout.before.points;
  const auto& a = r.holdout.after.points;
  for (std::size_t k = 0; k < b.size() && k < a.size(); ++k) {
    const StarRow& s = r.observations.rows[b[k].row];
    const double rad = std::hypot(s.x_px - r.base_x0, s.y_px - r.base_y0);
    out.push_back({s.frame, s.x_px, s.y_px, rad, b[k].ex_arcsec, b[k].ey_arcsec, a[k].ex_arcsec, a[k].ey_arcsec});
  }
  return out;
}

std::string field_svg(const RecalibrationResult& r, const std::vector<Pair>& p) {
  const double w = r.detector_width, h = r.detector_height;
  double worst = 1e-9;
  for (const Pair& q : p) worst = std::max({worst, std::hypot(q.bx, q.by), std::hypot(q.ax, q.ay)});
  const double scale = 0.06 * std::max(w, h) / worst;  // the largest arrow: 6 % of the detector
  SvgPlot plot(760, 640, "Recalibration: held-out residuals over the detector");
  plot.set_axes(-0.5, w - 0.5, -0.5, h - 0.5, "x (px)", "y (px)", true);
  plot.note("image-plane direction of each star's error (-dLy, -dLx); longest arrow " + num(worst) + " arcsec");
  for (const Pair& q : p) {
    plot.arrow(q.x, q.y, -q.by * scale, -q.bx * scale, kBefore, 1.0);
    plot.arrow(q.x, q.y, -q.ay * scale, -q.ax * scale, kAfter, 1.0);
  }
  plot.legend("before (base optics)", kBefore);
  plot.legend("after (recalibrated)", kAfter);
  return plot.str();
}

std::string radius_svg(const std::vector<Pair>& p) {
  double rmax = 1.0, emax = 1e-9;
  for (const Pair& q : p) {
    rmax = std::max(rmax, q.r);
    emax = std::max({emax, std::hypot(q.bx, q.by), std::hypot(q.ax, q.ay)});
  }
  SvgPlot plot(760, 480, "Recalibration: held-out residual against field radius");
  plot.set_axes(0.0, rmax * 1.05, 0.0, emax * 1.05, "distance from the principal point (px)", "residual (arcsec)");
  for (const Pair& q : p) {
    plot.dot(q.r, std::hypot(q.bx, q.by), 1.6, kBefore);
    plot.dot(q.r, std::hypot(q.ax, q.ay), 1.6, kAfter);
  }
  plot.legend("before (base optics)", kBefore);
  plot.legend("after (recalibrated)", kAfter);
  return plot.str();
}

}  // namespace

std::vector<std::pair<std::string, std::string>> recalibration_plots(const RecalibrationResult& r) {
  const std::vector<Pair> p = pairs(r);
  std::string field = "frame,x_px,y_px,before_x_arcsec,before_y_arcsec,after_x_arcsec,after_y_arcsec\n";
  std::string radius = "radius_px,before_arcsec,after_arcsec\n";
  for (const Pair& q : p) {
    field += std::to_string(q.frame) + "," + num(q.x) + "," + num(q.y) + "," + num(q.bx) + "," + num(q.by) + "," + num(q.ax) + "," + num(q.ay) + "\n";
    radius += num(q.r) + "," + num(std::hypot(q.bx, q.by)) + "," + num(std::hypot(q.ax, q.ay)) + "\n";
  }
  return {{"recal-residual-field.svg", field_svg(r, p)},
          {"recal-residual-field.csv", field},
          {"recal-residual-radius.svg", radius_svg(p)},
          {"recal-residual-radius.csv", radius}};
}

}  // namespace starcal::ground
