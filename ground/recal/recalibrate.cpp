// The recalibration pipeline (recalibrate.hpp).
#include "starcal/ground/recal/recalibrate.hpp"

#include <cmath>
#include <memory>
#include <stdexcept>
#include <string>

#include "starcal/common/table_header.hpp"
#include "starcal/flight/runtime.hpp"
#include "starcal/ground/io/input_error.hpp"
#include "starcal/ground/recal/recal_table.hpp"
#include "starcal/ground/table/table_report.hpp"

namespace starcal::ground {

namespace {

constexpr std::size_t kCap = common::kMaxMeshDim;
using Table = flight::CoefficientTable<double, kCap, kCap>;

std::unique_ptr<Table> decode_base(const std::vector<std::uint8_t>& bytes, const std::string& name) {
  auto t = std::make_unique<Table>();
  const common::TableStatus st = flight::decode_table(bytes.data(), bytes.size(), *t);
  if (st != common::TableStatus::kOk) {
    throw std::runtime_error(name + ": the flight runtime refuses the table: " + common::table_status_name(st));
  }
  return t;
}

/// One row through the base table (correct_star in double, as `apply`).
BaseStar base_star(const Table& t, const StarRow& s, bool thermal) {
  flight::FrameOptics<double> optics;
  BaseStar b;
  flight::CorrectedStar<double, double> r;
  if (thermal) {
    if (flight::optics_at(t, s.temperature_c, optics) != common::TableStatus::kOk) {
      throw std::logic_error("optics_at refused a finite temperature");
    }
    r = flight::correct_star(t, optics, s.x_px, s.y_px);
    b.f = optics.f;
    b.x0 = optics.x0;
    b.y0 = optics.y0;
  } else {
    r = flight::correct_star(t, s.x_px, s.y_px);
    b.f = t.f;
    b.x0 = t.x0;
    b.y0 = t.y0;
  }
  b.xc = r.x_px;
  b.yc = r.y_px;
  // The polynomial's coordinates as the runtime forms them: after the
  // S-curve step when the table has one (every row is on the detector).
  double xs = s.x_px, ys = s.y_px;
  if (t.scurve.bins != 0) flight::detail::scurve_correct(t.scurve, xs, ys);
  b.xn = xs * t.inv_scale - t.centre_xs;
  b.yn = ys * t.inv_scale - t.centre_ys;
  return b;
}

void check_on_detector(const StarObservations& obs, int w, int h) {
  for (const StarRow& s : obs.rows) {
    if (!(s.x_px >= -0.5 && s.x_px < w - 0.5 && s.y_px >= -0.5 && s.y_px < h - 0.5)) {
      fail_at(obs.files[s.file], s.line,
              "centroid (" + number_text(s.x_px) + ", " + number_text(s.y_px) + ") is off the " + std::to_string(w) +
                  " x " + std::to_string(h) + " detector");
    }
  }
}

void load_base(const RecalibrateOptions& o, RecalibrationResult& r, int& w, int& h) {
  if (o.table) {
    r.base_table = read_table_file(*o.table);
    r.from_table = true;
    common::TableHeader hd;
    if (common::parse_table_header(r.base_table.data(), r.base_table.size(), hd) != common::TableStatus::kOk) {
      throw std::runtime_error(o.table->string() + ": not a valid table");
    }
    w = hd.detector_width;
    h = hd.detector_height;
    if (o.detector_width != 0 && (o.detector_width != w || o.detector_height != h)) {
      throw std::runtime_error(o.table->string() + ": the table is for a " + std::to_string(w) + " x " + std::to_string(h) +
                               " detector, not the " + std::to_string(o.detector_width) + " x " +
                               std::to_string(o.detector_height) + " given");
    }
    return;
  }
  w = o.detector_width;
  h = o.detector_height;
  const double x0 = o.principal_point ? o.principal_point->first : 0.5 * (w - 1);
  const double y0 = o.principal_point ? o.principal_point->second : 0.5 * (h - 1);
  try {
    r.base_table = nominal_table(w, h, o.focal_px, x0, y0);
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(std::string("the nominal optics cannot form a table: ") + e.what());
  }
}

void make_stars(const RecalibrateOptions& o, RecalibrationResult& r) {
  int w = 0, h = 0;
  load_base(o, r, w, h);
  r.detector_width = w;
  r.detector_height = h;
  check_on_detector(r.observations, w, h);
  const std::string name = o.table ? o.table->string() : std::string("nominal optics");
  const auto t = decode_base(r.base_table, name);
  const bool thermal = read_thermal_block(r.base_table).has_value();
  if (thermal && !r.observations.has_temperature) {
    throw std::runtime_error(name + ": the table has a temperature model: the observations need a temperature_c column");
  }
  r.base_f = t->f;
  r.base_x0 = t->x0;
  r.base_y0 = t->y0;
  const std::vector<Eigen::Vector3d> dirs = apparent_directions(r.observations, o.place, r.place);
  r.stars.ref = dirs;
  r.stars.base.reserve(dirs.size());
  for (const StarRow& s : r.observations.rows) r.stars.base.push_back(base_star(*t, s, thermal));
}

std::vector<StarFrame> frames_of(const StarObservations& obs) {
  std::vector<std::size_t> file(obs.rows.size());
  std::vector<long long> frame(obs.rows.size());
  for (std::size_t k = 0; k < obs.rows.size(); ++k) {
    file[k] = obs.rows[k].file;
    frame[k] = obs.rows[k].frame;
  }
  return group_frames(file, frame);
}

void require_enough(const Screening& s, const std::string& where) {
  std::size_t stars = 0;
  for (const StarFrame& f : s.frames) stars += f.rows.size();
  if (s.frames.size() < kMinFrames || stars < kMinStars) {
    throw std::runtime_error(where + ": " + std::to_string(s.frames.size()) + " usable frames (" +
                             std::to_string(s.skipped.size()) + " skipped with fewer than " +
                             std::to_string(kMinStarsPerFrame) + " stars) and " + std::to_string(stars) +
                             " stars: a recalibration needs at least " + std::to_string(kMinFrames) + " frames and " +
                             std::to_string(kMinStars) + " stars");
  }
}

void add_warnings(RecalibrationResult& r) {
  if (!r.place.aberration) {
    r.warnings.push_back("no observer velocity: stellar aberration (up to ~25 arcsec, a scale of up to ~100 ppm in the "
                         "field) is not removed and biases the focal length");
  }
  const Eigen::Matrix4d& c = r.fit.covariance;
  if (r.fit.free[0] && r.fit.free[3]) {
    const double corr = c(0, 3) / std::sqrt(c(0, 0) * c(3, 3));
    if (std::fabs(corr) > 0.95) {
      r.warnings.push_back("focal length and radial term correlate at " + number_text(corr) +
                           ": the data cannot separate them (spread the stars wider, or --free focal,principal_point)");
    }
  }
  if (r.fit.free[1] && std::max(std::sqrt(c(1, 1)), std::sqrt(c(2, 2))) > 0.2) {
    r.warnings.push_back("principal point standard error above 0.2 px: it is poorly determined by these stars");
  }
}

/// The base and the new optics on other files' frames, screened with the
/// new optics (the same stars for both).
void score_separately(const RecalibrateOptions& o, RecalibrationResult& r) {
  if (o.score.empty()) return;
  RecalibrationResult s;
  s.observations = read_star_observations(o.score);
  if (s.observations.has_velocity != r.observations.has_velocity) {
    fail_at(o.score.front().string(), 0, "the scored files and the fitted ones must both have, or both lack, the velocity columns");
  }
  make_stars(o, s);
  const Screening sc = screen_frames(s.stars, frames_of(s.observations), r.fit.change, 0.1 / s.base_f);
  SeparateScore out;
  out.frames_used = sc.frames.size();
  out.frames_skipped = sc.skipped.size();
  out.rejected = sc.rejected.size();
  std::vector<ResidualPoint> before, after;
  score_frames(s.stars, sc.frames, OpticsDelta{}, before);
  score_frames(s.stars, sc.frames, r.fit.change, after);
  out.before = residual_figures(std::move(before));
  out.after = residual_figures(std::move(after));
  r.separate = std::move(out);
}

}  // namespace

RecalibrationResult recalibrate(const RecalibrateOptions& o) {
  RecalibrationResult r;
  r.observations = read_star_observations(o.observations);
  make_stars(o, r);
  r.frames_read = frames_of(r.observations);
  const std::string where = o.observations.front().string();
  // A star within 0.1 px of its frame's fit is never called misidentified.
  const double floor_rad = 0.1 / r.base_f;
  Screening first = screen_frames(r.stars, r.frames_read, OpticsDelta{}, floor_rad);
  require_enough(first, where);
  const OpticsFit rough = fit_optics_change(r.stars, first.frames, o.free);
  // Screen again with the fitted optics (a large change of f at the field's
  // edge would otherwise look like a misidentification), then refit.
  r.screening = screen_frames(r.stars, r.frames_read, rough.change, floor_rad);
  require_enough(r.screening, where);
  r.fit = fit_optics_change(r.stars, r.screening.frames, o.free, rough.change);
  r.holdout = kfold_holdout(r.stars, r.screening.frames, o.free);
  score_separately(o, r);
  add_warnings(r);
  try {
    r.new_table = recalibrated_table(r.base_table, r.fit.change, r.from_table);
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(e.what());
  }
  return r;
}

}  // namespace starcal::ground
