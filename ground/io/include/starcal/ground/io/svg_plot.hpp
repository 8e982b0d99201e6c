// A small SVG writer for the fitter's plots (residual vectors over the field,
// boundary jumps) and later ones (star trails, attitude): a frame with data
// axes, ticks, labels, a title and a legend; primitives in data coordinates.
#pragma once

#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace starcal::ground {

class SvgPlot {
 public:
  SvgPlot(int width_px, int height_px, std::string title);

  /// Data ranges and axis labels (with units). y_down: y grows downwards,
  /// as on a detector (pixel rows).
  void set_axes(double x_min, double x_max, double y_min, double y_max, std::string x_label, std::string y_label,
                bool y_down = false);

  void line(double x1, double y1, double x2, double y2, std::string_view colour, double width_px = 1.0);
  void polyline(const std::vector<std::pair<double, double>>& points, std::string_view colour, double width_px = 1.0);
  /// An arrow from (x, y) by (dx, dy), all in data units (scale vectors
  /// beforehand). Clipped to the plot area: the part outside is not drawn,
  /// and the head only when the tip is inside.
  void arrow(double x, double y, double dx, double dy, std::string_view colour, double width_px = 1.0);
  void dot(double x, double y, double radius_px, std::string_view colour);
  /// Text at a data position.
  void text(double x, double y, std::string_view s, int size_px = 11, std::string_view colour = "#000");
  /// A legend line (drawn in the top-right corner, in order of calls); shown
  /// only when something of that colour was drawn, so that the legend never
  /// names what the plot does not show.
  void legend(std::string label, std::string colour);
  /// A note line under the title.
  void note(std::string s);
  /// A scale arrow under the legend lines: `length` in data x units (an
  /// arrow of that length drawn with the plot's arrow scale), labelled with
  /// what it stands for (e.g. "1 arcsec"). Always shown.
  void legend_arrow(double length, std::string label, std::string colour = "#000");

  std::string str() const;

 private:
  double px(double x) const;
  double py(double y) const;
  int w_, h_;
  std::string title_;
  double x0_ = 0, x1_ = 1, y0_ = 0, y1_ = 1;
  bool y_down_ = false;
  std::string xl_, yl_;
  std::string body_;
  std::vector<std::pair<std::string, std::string>> legend_;
  std::vector<std::string> notes_;
  struct LegendArrow {
    double length;
    std::string label, colour;
  };
  std::vector<LegendArrow> legend_arrows_;
  std::vector<std::string> drawn_colours_;
  void used(std::string_view colour);
};

/// The factor that draws vectors over a field legibly: the 95th percentile
/// of `lengths` times the factor is at most `target` (both in data units),
/// rounded down to 1, 2 or 5 times a power of ten so that it reads as a
/// round number. Lengths scaled by s give a factor scaled by 1/s (to the
/// rounding). 1 when every length is zero or none is finite.
double arrow_scale(const std::vector<double>& lengths, double target);

/// The q-quantile (0..1, nearest rank) of the finite values; 0 when none.
double quantile(std::vector<double> values, double q);

/// The largest 1-2-5 number not above v (v > 0), e.g. 0.3 -> 0.2, 70 -> 50.
double round_down_125(double v);

/// "Nice" tick positions covering [lo, hi].
std::vector<double> nice_ticks(double lo, double hi, int target = 6);

}  // namespace starcal::ground
