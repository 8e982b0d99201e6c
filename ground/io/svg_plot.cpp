#include "starcal/ground/io/svg_plot.hpp"

#include <cmath>
#include <algorithm>
#include <cstdio>

namespace starcal::ground {

namespace {

constexpr double kLeft = 70, kRight = 20, kTop = 50, kBottom = 50;

std::string esc(std::string_view s) {
  std::string o;
  for (char c : s) {
    switch (c) {
      case '<': o += "&lt;"; break;
      case '>': o += "&gt;"; break;
      case '&': o += "&amp;"; break;
      case '"': o += "&quot;"; break;
      default: o += c;
    }
  }
  return o;
}

std::string num(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.2f", v);
  return b;
}

std::string tick_label(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%g", std::abs(v) < 1e-12 ? 0.0 : v);
  return b;
}

}  // namespace

std::vector<double> nice_ticks(double lo, double hi, int target) {
  std::vector<double> t;
  if (!(hi > lo) || target < 1) return t;
  const double raw = (hi - lo) / target;
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  double step = mag;
  for (double m : {1.0, 2.0, 5.0, 10.0}) {
    step = m * mag;
    if (step >= raw) break;
  }
  for (double v = std::ceil(lo / step) * step; v <= hi + 1e-9 * step; v += step) t.push_back(v);
  return t;
}

double quantile(std::vector<double> values, double q) {
  values.erase(std::remove_if(values.begin(), values.end(), [](double v) { return !std::isfinite(v); }), values.end());
  if (values.empty()) return 0.0;
  std::sort(values.begin(), values.end());
  const double rank = std::ceil(std::clamp(q, 0.0, 1.0) * static_cast<double>(values.size()));
  const std::size_t k = rank < 1.0 ? 0 : static_cast<std::size_t>(rank) - 1;
  return values[std::min(k, values.size() - 1)];
}

double round_down_125(double v) {
  if (!(v > 0.0) || !std::isfinite(v)) return 1.0;
  // The relative nudge keeps an exact 1-2-5 number (10, 200) itself despite
  // the rounding of log10 and pow.
  const double decade = std::pow(10.0, std::floor(std::log10(v) + 1e-12));
  const double m = v / decade;
  return (m >= 5.0 * (1 - 1e-12) ? 5.0 : m >= 2.0 * (1 - 1e-12) ? 2.0 : 1.0) * decade;
}

double arrow_scale(const std::vector<double>& lengths, double target) {
  const double p95 = quantile(lengths, 0.95);
  if (!(p95 > 0.0) || !(target > 0.0)) return 1.0;
  return round_down_125(target / p95);
}

SvgPlot::SvgPlot(int w, int h, std::string title) : w_(w), h_(h), title_(std::move(title)) {}

void SvgPlot::set_axes(double x_min, double x_max, double y_min, double y_max, std::string xl, std::string yl, bool y_down) {
  x0_ = x_min;
  x1_ = x_max > x_min ? x_max : x_min + 1;
  y0_ = y_min;
  y1_ = y_max > y_min ? y_max : y_min + 1;
  xl_ = std::move(xl);
  yl_ = std::move(yl);
  y_down_ = y_down;
}

double SvgPlot::px(double x) const { return kLeft + (x - x0_) / (x1_ - x0_) * (w_ - kLeft - kRight); }
double SvgPlot::py(double y) const {
  const double f = (y - y0_) / (y1_ - y0_);
  return y_down_ ? kTop + f * (h_ - kTop - kBottom) : h_ - kBottom - f * (h_ - kTop - kBottom);
}

void SvgPlot::used(std::string_view c) {
  for (const auto& d : drawn_colours_) {
    if (d == c) return;
  }
  drawn_colours_.emplace_back(c);
}

void SvgPlot::line(double x1, double y1, double x2, double y2, std::string_view c, double wd) {
  used(c);
  body_ += "<line x1=\"" + num(px(x1)) + "\" y1=\"" + num(py(y1)) + "\" x2=\"" + num(px(x2)) + "\" y2=\"" + num(py(y2)) +
           "\" stroke=\"" + std::string(c) + "\" stroke-width=\"" + num(wd) + "\"/>\n";
}

void SvgPlot::polyline(const std::vector<std::pair<double, double>>& pts, std::string_view c, double wd) {
  if (!pts.empty()) used(c);
  body_ += "<polyline fill=\"none\" stroke=\"" + std::string(c) + "\" stroke-width=\"" + num(wd) + "\" points=\"";
  for (const auto& [x, y] : pts) body_ += num(px(x)) + "," + num(py(y)) + " ";
  body_ += "\"/>\n";
}

void SvgPlot::arrow(double x, double y, double dx, double dy, std::string_view c, double wd) {
  double ax = px(x), ay = py(y), bx = px(x + dx), by = py(y + dy);
  // Liang-Barsky against the frame, in drawing coordinates.
  const double l = kLeft, r = w_ - kRight, t = kTop, b = h_ - kBottom;
  const double ex = bx - ax, ey = by - ay;
  double u0 = 0.0, u1 = 1.0;
  const double pk[4] = {-ex, ex, -ey, ey};
  const double qk[4] = {ax - l, r - ax, ay - t, b - ay};
  for (int k = 0; k < 4; ++k) {
    if (pk[k] == 0.0) {
      if (qk[k] < 0.0) return;  // parallel to this edge and outside it
      continue;
    }
    const double u = qk[k] / pk[k];
    if (pk[k] < 0.0) u0 = std::max(u0, u);
    else u1 = std::min(u1, u);
  }
  if (u0 > u1) return;
  const bool tip_inside = u1 >= 1.0;
  const double cx0 = ax + u0 * ex, cy0 = ay + u0 * ey;
  bx = ax + u1 * ex;
  by = ay + u1 * ey;
  ax = cx0;
  ay = cy0;
  used(c);
  body_ += "<line x1=\"" + num(ax) + "\" y1=\"" + num(ay) + "\" x2=\"" + num(bx) + "\" y2=\"" + num(by) + "\" stroke=\"" +
           std::string(c) + "\" stroke-width=\"" + num(wd) + "\"/>\n";
  const double len = std::hypot(bx - ax, by - ay);
  if (len < 1e-6 || !tip_inside) return;
  const double ux = (bx - ax) / len, uy = (by - ay) / len;
  const double head = std::min(5.0, 0.4 * len);
  const double lx = bx - head * (ux - 0.5 * uy), ly = by - head * (uy + 0.5 * ux);
  const double rx = bx - head * (ux + 0.5 * uy), ry = by - head * (uy - 0.5 * ux);
  body_ += "<polygon fill=\"" + std::string(c) + "\" points=\"" + num(bx) + "," + num(by) + " " + num(lx) + "," + num(ly) +
           " " + num(rx) + "," + num(ry) + "\"/>\n";
}

void SvgPlot::dot(double x, double y, double r, std::string_view c) {
  used(c);
  body_ += "<circle cx=\"" + num(px(x)) + "\" cy=\"" + num(py(y)) + "\" r=\"" + num(r) + "\" fill=\"" + std::string(c) + "\"/>\n";
}

void SvgPlot::text(double x, double y, std::string_view s, int size, std::string_view c) {
  body_ += "<text x=\"" + num(px(x)) + "\" y=\"" + num(py(y)) + "\" font-size=\"" + std::to_string(size) + "\" fill=\"" +
           std::string(c) + "\">" + esc(s) + "</text>\n";
}

void SvgPlot::legend(std::string label, std::string colour) { legend_.emplace_back(std::move(label), std::move(colour)); }
void SvgPlot::note(std::string s) { notes_.push_back(std::move(s)); }
void SvgPlot::legend_arrow(double length, std::string label, std::string colour) {
  legend_arrows_.push_back({length, std::move(label), std::move(colour)});
}

std::string SvgPlot::str() const {
  std::string o = "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" +
                  std::to_string(w_) + "\" height=\"" + std::to_string(h_) + "\" viewBox=\"0 0 " + std::to_string(w_) +
                  " " + std::to_string(h_) + "\" font-family=\"sans-serif\">\n";
  o += "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n";
  o += "<text x=\"" + num(w_ / 2.0) + "\" y=\"20\" font-size=\"15\" text-anchor=\"middle\">" + esc(title_) + "</text>\n";
  for (std::size_t k = 0; k < notes_.size(); ++k) {
    o += "<text x=\"" + num(w_ / 2.0) + "\" y=\"" + num(36 + 12.0 * static_cast<double>(k)) +
         "\" font-size=\"10\" text-anchor=\"middle\" fill=\"#444\">" + esc(notes_[k]) + "</text>\n";
  }
  const double l = kLeft, r = w_ - kRight, t = kTop, b = h_ - kBottom;
  o += "<rect x=\"" + num(l) + "\" y=\"" + num(t) + "\" width=\"" + num(r - l) + "\" height=\"" + num(b - t) +
       "\" fill=\"none\" stroke=\"#000\"/>\n";
  for (double v : nice_ticks(x0_, x1_)) {
    o += "<line x1=\"" + num(px(v)) + "\" y1=\"" + num(b) + "\" x2=\"" + num(px(v)) + "\" y2=\"" + num(b + 5) + "\" stroke=\"#000\"/>";
    o += "<text x=\"" + num(px(v)) + "\" y=\"" + num(b + 17) + "\" font-size=\"10\" text-anchor=\"middle\">" + tick_label(v) + "</text>\n";
  }
  for (double v : nice_ticks(y0_, y1_)) {
    o += "<line x1=\"" + num(l - 5) + "\" y1=\"" + num(py(v)) + "\" x2=\"" + num(l) + "\" y2=\"" + num(py(v)) + "\" stroke=\"#000\"/>";
    o += "<text x=\"" + num(l - 8) + "\" y=\"" + num(py(v) + 3) + "\" font-size=\"10\" text-anchor=\"end\">" + tick_label(v) + "</text>\n";
  }
  o += "<text x=\"" + num((l + r) / 2) + "\" y=\"" + num(h_ - 12.0) + "\" font-size=\"12\" text-anchor=\"middle\">" + esc(xl_) + "</text>\n";
  o += "<text transform=\"translate(16," + num((t + b) / 2) + ") rotate(-90)\" font-size=\"12\" text-anchor=\"middle\">" + esc(yl_) + "</text>\n";
  // Everything drawn in data coordinates stays inside the frame.
  o += "<defs><clipPath id=\"plot-area\"><rect x=\"" + num(l) + "\" y=\"" + num(t) + "\" width=\"" + num(r - l) +
       "\" height=\"" + num(b - t) + "\"/></clipPath></defs>\n";
  o += "<g clip-path=\"url(#plot-area)\">\n" + body_ + "</g>\n";
  std::size_t shown = 0;
  for (std::size_t k = 0; k < legend_.size(); ++k) {
    bool drawn = false;
    for (const auto& d : drawn_colours_) drawn = drawn || d == legend_[k].second;
    if (!drawn) continue;
    const double y = t + 14 + 14.0 * static_cast<double>(shown++);
    o += "<line x1=\"" + num(r - 190) + "\" y1=\"" + num(y - 4) + "\" x2=\"" + num(r - 170) + "\" y2=\"" + num(y - 4) +
         "\" stroke=\"" + legend_[k].second + "\" stroke-width=\"3\"/>";
    o += "<text x=\"" + num(r - 165) + "\" y=\"" + num(y) + "\" font-size=\"10\">" + esc(legend_[k].first) + "</text>\n";
  }
  // Scale arrows: drawn with the data's x scale, so that each is exactly as
  // long as an arrow of that length in the plot.
  const double per_unit = (r - l) / (x1_ - x0_);
  for (const auto& a : legend_arrows_) {
    const double y = t + 14 + 14.0 * static_cast<double>(shown++);
    const double len = std::clamp(a.length * per_unit, 0.0, 100.0);
    const double x_tip = r - 190 + len;
    o += "<g class=\"legend-arrow\" data-length-px=\"" + num(len) + "\"><line x1=\"" + num(r - 190) + "\" y1=\"" +
         num(y - 4) + "\" x2=\"" + num(x_tip) + "\" y2=\"" + num(y - 4) + "\" stroke=\"" + a.colour +
         "\" stroke-width=\"1.5\"/>";
    o += "<polygon fill=\"" + a.colour + "\" points=\"" + num(x_tip) + "," + num(y - 4) + " " + num(x_tip - 5) + "," +
         num(y - 6.5) + " " + num(x_tip - 5) + "," + num(y - 1.5) + "\"/>";
    o += "<text x=\"" + num(r - 185 + std::max(len, 20.0)) + "\" y=\"" + num(y) + "\" font-size=\"10\">" + esc(a.label) +
         "</text></g>\n";
  }
  o += "</svg>\n";
  return o;
}

}  // namespace starcal::ground
