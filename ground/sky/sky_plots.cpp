// The sky test's pictures (the paper's Figs. 5 and 6), drawn with
// svg_plot.hpp, each with its data as CSV beside it.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <string>

#include "starcal/ground/io/atomic_file.hpp"
#include "starcal/ground/sky/sky_pipeline.hpp"
#include "starcal/ground/io/svg_plot.hpp"

namespace starcal::ground {
namespace {

const char* kPalette[] = {"#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd",
                          "#8c564b", "#e377c2", "#7f7f7f", "#bcbd22", "#17becf"};

std::string fmt(const char* f, double a, double b = 0.0) {
  char buf[160];
  std::snprintf(buf, sizeof buf, f, a, b);
  return buf;
}

std::string trails_svg(const SkyPipelineResult& r) {
  const int w = r.sim.sensor.width_px, h = r.sim.sensor.height_px;
  SvgPlot p(760, 800, "Sky test: star trails over the detector (cf. the paper's Fig. 5a)");
  p.set_axes(-0.5, w - 0.5, -0.5, h - 0.5, "x (px)", "y (px)", true);
  p.note(fmt("%.0f frames at %.2f s; ", r.options.sky.frames, r.options.sky.period_s) +
         fmt("sky drift %.4f deg/s (%.0f deg over the run); ", r.options.sky.drift_rate_deg_per_s,
             r.options.sky.drift_rate_deg_per_s * r.options.sky.frames * r.options.sky.period_s) +
         fmt("%.0f distinct stars, %.1f per frame on average", r.sky.distinct_stars, r.sky.mean_stars_per_frame));
  // The calibration mesh nodes, for reference.
  const auto& mesh = r.fit.model.mesh;
  for (std::size_t k = 0; k < mesh.node_x.size(); ++k) p.dot(mesh.node_x[k], mesh.node_y[k], 2.5, "#999");
  std::map<int, std::vector<std::pair<double, double>>> trails;
  std::map<int, int> last_frame;
  int colour = 0;
  std::map<int, int> colour_of;
  auto flush = [&](int star) {
    auto& pts = trails[star];
    if (pts.size() >= 2) p.polyline(pts, kPalette[colour_of[star] % 10], 1.2);
    pts.clear();
  };
  for (const auto& t : r.sky.trails) {
    if (!colour_of.count(t.star)) colour_of[t.star] = colour++;
    auto it = last_frame.find(t.star);
    if (it != last_frame.end() && t.frame - it->second > r.sky.trail_stride) flush(t.star);  // left and came back
    trails[t.star].emplace_back(t.x_px, t.y_px);
    last_frame[t.star] = t.frame;
  }
  for (auto& [star, pts] : trails) flush(star);
  p.legend("star trail (one colour per star)", kPalette[0]);
  p.legend("calibration node", "#999");
  return p.str();
}

// Decimated copy for plotting (at most ~max_points).
std::vector<std::pair<double, double>> series(const std::vector<double>& t, const std::vector<double>& v,
                                              std::size_t max_points) {
  std::vector<std::pair<double, double>> out;
  const std::size_t stride = std::max<std::size_t>(1, t.size() / max_points);
  for (std::size_t i = 0; i < t.size(); i += stride) out.emplace_back(t[i], v[i]);
  return out;
}

std::string attitude_svg(const SkyPipelineResult& r, std::size_t model, bool x_axis) {
  const auto& m = r.sky.models[model];
  const auto& total = x_axis ? m.err_x_arcsec : m.err_y_arcsec;
  const auto& trend = x_axis ? m.trend_x_arcsec : m.trend_y_arcsec;
  const double mean = x_axis ? m.mean_x_arcsec : m.mean_y_arcsec;
  std::vector<double> tc(total.size()), trc(trend.size());
  for (std::size_t i = 0; i < total.size(); ++i) tc[i] = total[i] - mean;
  for (std::size_t i = 0; i < trend.size(); ++i) trc[i] = trend[i] - mean;
  double lim = 0.0;
  for (double v : tc) lim = std::max(lim, std::abs(v));
  lim = std::ceil(lim * 1.05 + 0.1);
  const char axis = x_axis ? 'x' : 'y';
  SvgPlot p(900, 420, std::string("Sky test: attitude error about the sensor ") + axis + " axis, " + m.name +
                          " model (cf. the paper's Fig. 6)");
  const double t_end = r.sky.time_s.empty() ? 1.0 : r.sky.time_s.back();
  p.set_axes(0.0, t_end, -lim, lim, "time (s)", std::string("attitude error ") + axis + " (arcsec)");
  p.note(fmt("total 3 sigma %.2f arcsec; low-frequency (trend) 3 sigma %.2f arcsec; ",
             x_axis ? m.total_x_3sigma_arcsec : m.total_y_3sigma_arcsec, x_axis ? m.lsfe_x_arcsec : m.lsfe_y_arcsec) +
         fmt("trend = centred %.0f s moving average; constant offset %.2f arcsec removed", r.options.sky.trend_window_s,
             mean));
  p.line(0.0, 0.0, t_end, 0.0, "#bbb", 0.8);
  p.polyline(series(r.sky.time_s, tc, 4000), "#9ecae1", 0.6);
  p.polyline(series(r.sky.time_s, trc, 4000), "#d62728", 2.0);
  p.legend("total error (per frame)", "#9ecae1");
  p.legend("trend (low-frequency error)", "#d62728");
  return p.str();
}

std::string trends_svg(const SkyPipelineResult& r, bool x_axis) {
  const char axis = x_axis ? 'x' : 'y';
  double lim = 0.0;
  for (const auto& m : r.sky.models) {
    const auto& tr = x_axis ? m.trend_x_arcsec : m.trend_y_arcsec;
    const double mean = x_axis ? m.mean_x_arcsec : m.mean_y_arcsec;
    for (double v : tr) lim = std::max(lim, std::abs(v - mean));
  }
  lim = std::ceil(lim * 1.1 + 0.05);
  SvgPlot p(900, 420, std::string("Sky test: low-frequency attitude error about ") + axis + ", every model");
  const double t_end = r.sky.time_s.empty() ? 1.0 : r.sky.time_s.back();
  p.set_axes(0.0, t_end, -lim, lim, "time (s)", std::string("trend of attitude error ") + axis + " (arcsec)");
  p.note(fmt("centred %.0f s moving average of the per-frame error, mean removed; %.1f stars per frame",
             r.options.sky.trend_window_s, r.sky.mean_stars_per_frame));
  for (std::size_t k = 0; k < r.sky.models.size(); ++k) {
    const auto& m = r.sky.models[k];
    const auto& tr = x_axis ? m.trend_x_arcsec : m.trend_y_arcsec;
    const double mean = x_axis ? m.mean_x_arcsec : m.mean_y_arcsec;
    std::vector<double> c(tr.size());
    for (std::size_t i = 0; i < tr.size(); ++i) c[i] = tr[i] - mean;
    p.polyline(series(r.sky.time_s, c, 3000), kPalette[k % 10], 1.4);
    p.legend(m.name + fmt(" (3 sigma %.2f arcsec)", x_axis ? m.lsfe_x_arcsec : m.lsfe_y_arcsec), kPalette[k % 10]);
  }
  return p.str();
}

// The data of each plot, as CSV beside it (full resolution, not decimated).
std::string num(double v) {
  char b[40];
  std::snprintf(b, sizeof b, "%.9g", v);
  return b;
}

std::string trails_csv(const SkyPipelineResult& r) {
  std::string o = "star,frame,x_px,y_px\n";
  for (const auto& t : r.sky.trails) {
    o += std::to_string(t.star) + "," + std::to_string(t.frame) + "," + num(t.x_px) + "," + num(t.y_px) + "\n";
  }
  return o;
}

std::string attitude_csv(const SkyPipelineResult& r, std::size_t model, bool x_axis) {
  const auto& m = r.sky.models[model];
  const auto& total = x_axis ? m.err_x_arcsec : m.err_y_arcsec;
  const auto& trend = x_axis ? m.trend_x_arcsec : m.trend_y_arcsec;
  const double mean = x_axis ? m.mean_x_arcsec : m.mean_y_arcsec;
  std::string o = "time_s,error_arcsec,trend_arcsec\n";
  for (std::size_t i = 0; i < r.sky.time_s.size() && i < total.size(); ++i) {
    o += num(r.sky.time_s[i]) + "," + num(total[i] - mean) + ",";
    if (i < trend.size()) o += num(trend[i] - mean);
    o += '\n';
  }
  return o;
}

std::string trends_csv(const SkyPipelineResult& r, bool x_axis) {
  std::string o = "time_s";
  for (const auto& m : r.sky.models) {
    o += ',';
    o += m.name;
    o += "_trend_arcsec";
  }
  o += "\n";
  for (std::size_t i = 0; i < r.sky.time_s.size(); ++i) {
    o += num(r.sky.time_s[i]);
    for (const auto& m : r.sky.models) {
      const auto& tr = x_axis ? m.trend_x_arcsec : m.trend_y_arcsec;
      o += ',';
      if (i < tr.size()) o += num(tr[i] - (x_axis ? m.mean_x_arcsec : m.mean_y_arcsec));
    }
    o += "\n";
  }
  return o;
}

}  // namespace

std::map<std::string, std::string> sky_plots(const SkyPipelineResult& r) {
  std::map<std::string, std::string> out;
  out["sky-trails.svg"] = trails_svg(r);
  out["sky-trails.csv"] = trails_csv(r);
  std::size_t zone = 0;
  for (std::size_t k = 0; k < r.sky.models.size(); ++k)
    if (r.sky.models[k].name == "zone") zone = k;
  out["sky-attitude-x.svg"] = attitude_svg(r, zone, true);
  out["sky-attitude-x.csv"] = attitude_csv(r, zone, true);
  out["sky-attitude-y.svg"] = attitude_svg(r, zone, false);
  out["sky-attitude-y.csv"] = attitude_csv(r, zone, false);
  out["sky-trends-x.svg"] = trends_svg(r, true);
  out["sky-trends-x.csv"] = trends_csv(r, true);
  out["sky-trends-y.svg"] = trends_svg(r, false);
  out["sky-trends-y.csv"] = trends_csv(r, false);
  return out;
}

std::vector<std::filesystem::path> write_sky_plots(const SkyPipelineResult& r, const std::filesystem::path& dir) {
  check_output_folder({dir, "plot folder"});
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw std::runtime_error("sky: cannot create the plot folder " + dir.string() + ": " + ec.message());
  std::vector<std::filesystem::path> written;
  for (const auto& [name, svg] : sky_plots(r)) {
    write_file_atomically(dir / name, svg);
    written.push_back(dir / name);
  }
  return written;
}

}  // namespace starcal::ground
