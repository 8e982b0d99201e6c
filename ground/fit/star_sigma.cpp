// The per-cell 1σ of a star direction (see star_sigma.hpp).
#include "starcal/ground/fit/star_sigma.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <stdexcept>

#include <Eigen/Core>

#include "starcal/common/table_layout.hpp"
#include "starcal/common/table_sigma_encoder.hpp"
#include "starcal/flight/runtime.hpp"
#include "starcal/ground/core/geometry.hpp"
#include "starcal/ground/fit/evaluation.hpp"
#include "starcal/ground/models/zone_model.hpp"

namespace starcal::ground {

namespace {

constexpr std::size_t kCap = common::kMaxMeshDim;
using FlightTable = flight::CoefficientTable<double, kCap, kCap>;

/// Sums of squares per cell and axis, and their sample counts.
struct CellSums {
  std::vector<Eigen::Vector2d> ss;
  std::vector<int> n;
  Eigen::Vector2d total = Eigen::Vector2d::Zero();
  std::size_t count = 0;
  explicit CellSums(std::size_t cells) : ss(cells, Eigen::Vector2d::Zero()), n(cells, 0) {}
  void add(std::size_t cell, const Eigen::Vector2d& sq) {
    ss[cell] += sq;
    ++n[cell];
    total += sq;
    ++count;
  }
  Eigen::Vector2d global() const { return count == 0 ? Eigen::Vector2d::Zero() : Eigen::Vector2d(total / static_cast<double>(count)); }
  /// The cell's mean square pooled toward the global one (star_sigma.hpp).
  Eigen::Vector2d pooled(std::size_t cell) const {
    return (ss[cell] + kStarSigmaPriorSamples * global()) / (n[cell] + kStarSigmaPriorSamples);
  }
};

std::size_t cell_index(const CalibrationModel& m, double x, double y) {
  const ZoneCorrection z = zone_correction(m, x, y);
  return static_cast<std::size_t>(z.cell_j * (m.mesh.nx - 1) + z.cell_i);
}

/// The held-out residuals of the written table, run by the flight runtime.
CellSums model_residuals(const CalibrationModel& m, std::span<const std::uint8_t> table,
                         std::span<const TurntablePoint> validation, std::size_t cells) {
  auto t = std::make_unique<FlightTable>();
  const common::TableStatus st = flight::decode_table(table.data(), table.size(), *t);
  if (st != common::TableStatus::kOk) {
    throw std::logic_error(std::string("star sigma: the written table does not load: ") + common::table_status_name(st));
  }
  CellSums s(cells);
  for (const TurntablePoint& p : validation) {
    const auto r = flight::correct_star(*t, p.x_px, p.y_px);
    if ((r.status & (common::kStarNonFinite | common::kStarNumericalFault | common::kStarOffDetector)) != 0u) continue;
    const Eigen::Vector3d lc(r.v.x, r.v.y, r.v.z);
    const Eigen::Vector2d e = angle_error(reference_vector(m.alignment, p.azimuth_deg, p.elevation_deg), lc) * kArcsecPerRad;
    s.add(cell_index(m, p.x_px, p.y_px), e.cwiseAbs2());
  }
  return s;
}

/// The nearest lattice value's index, or -1 beyond the tolerance.
int lattice_index(const std::vector<double>& values, double v, double tolerance) {
  int best = -1;
  double d_best = std::numeric_limits<double>::infinity();
  for (std::size_t k = 0; k < values.size(); ++k) {
    const double d = std::abs(values[k] - v);
    if (d < d_best) {
      d_best = d;
      best = static_cast<int>(k);
    }
  }
  return d_best <= tolerance ? best : -1;
}

/// Direction error (arcsec², per axis) of a centroid error of 1 px² along
/// x and along y at the cell's centre: the squared derivatives of the
/// pinhole (eq. 10) through the angle error (eqs. 11-12).
Eigen::Matrix2d pixel_to_arcsec_sq(const CalibrationModel& m, std::size_t cell) {
  const ZoneMesh& z = m.mesh;
  const int i = static_cast<int>(cell % static_cast<std::size_t>(z.nx - 1)), j = static_cast<int>(cell / static_cast<std::size_t>(z.nx - 1));
  double cx = 0.0, cy = 0.0;
  for (int dj = 0; dj < 2; ++dj) {
    for (int di = 0; di < 2; ++di) {
      cx += 0.25 * z.node_x[static_cast<std::size_t>((j + dj) * z.nx + i + di)];
      cy += 0.25 * z.node_y[static_cast<std::size_t>((j + dj) * z.nx + i + di)];
    }
  }
  const Eigen::Vector3d v = star_vector(m.intrinsics, cx, cy);
  const Eigen::Vector2d ex = angle_error(v, star_vector(m.intrinsics, cx + 1.0, cy)) * kArcsecPerRad;
  const Eigen::Vector2d ey = angle_error(v, star_vector(m.intrinsics, cx, cy + 1.0)) * kArcsecPerRad;
  Eigen::Matrix2d out;  // out(axis, pixel direction)
  out << ex.x() * ex.x(), ey.x() * ey.x(), ex.y() * ex.y(), ey.y() * ey.y();
  return out;
}

/// The frame-to-frame scatter (px², per centroid axis) of the campaign's
/// rows about their node's mean, per cell. Rows the campaign's clip
/// rejected (beyond 5 of its σ) and rows of absent nodes are left out.
CellSums frame_scatter(const CalibrationModel& m, const Campaign& c, std::span<const TurntableRow> rows,
                       std::size_t cells) {
  CellSums s(cells);
  const double clip_x = 5.0 * c.clip_sigma_x_px, clip_y = 5.0 * c.clip_sigma_y_px;
  for (const TurntableRow& r : rows) {
    const int ia = lattice_index(c.azimuths_deg, r.azimuth_deg, c.azimuth_tolerance_deg);
    const int ie = lattice_index(c.elevations_deg, r.elevation_deg, c.elevation_tolerance_deg);
    if (ia < 0 || ie < 0) continue;
    const CampaignNode& node = c.node(ia, ie);
    if (!node.present || node.frames_used < 2) continue;
    const double dx = r.x_px - node.x_px, dy = r.y_px - node.y_px;
    if ((clip_x > 0.0 && std::abs(dx) > clip_x) || (clip_y > 0.0 && std::abs(dy) > clip_y)) continue;
    const double unbias = static_cast<double>(node.frames_used) / (node.frames_used - 1);
    s.add(cell_index(m, r.x_px, r.y_px), Eigen::Vector2d(dx * dx, dy * dy) * unbias);
  }
  return s;
}

}  // namespace

StarSigmaEstimate estimate_star_sigma(const CalibrationModel& model, std::span<const std::uint8_t> table,
                                      const Campaign& campaign, std::span<const TurntableRow> campaign_rows,
                                      std::span<const TurntablePoint> validation, const std::string& validation_source) {
  StarSigmaEstimate e;
  e.nx = model.mesh.nx;
  e.ny = model.mesh.ny;
  const std::size_t cells = static_cast<std::size_t>(e.nx - 1) * static_cast<std::size_t>(e.ny - 1);
  const CellSums res = model_residuals(model, table, validation, cells);
  if (res.count == 0) {
    throw std::runtime_error(validation_source + ": no held-out point on the detector: the star weights (--star-sigma) "
                             "are fitted from the validation set's residuals");
  }
  const CellSums frames = frame_scatter(model, campaign, campaign_rows, cells);
  e.validation_points = res.count;
  e.frame_samples = frames.count;
  Eigen::Vector2d frame_global = Eigen::Vector2d::Zero(), sigma_global = Eigen::Vector2d::Zero();
  e.cells.resize(cells);
  for (std::size_t c = 0; c < cells; ++c) {
    const Eigen::Matrix2d to_arcsec = pixel_to_arcsec_sq(model, c);
    const Eigen::Vector2d frame = to_arcsec * frames.pooled(c);
    const Eigen::Vector2d var = res.pooled(c) + frame;
    frame_global += to_arcsec * frames.global() / static_cast<double>(cells);
    sigma_global += var / static_cast<double>(cells);
    e.cells[c] = {std::sqrt(var.x()), std::sqrt(var.y()), res.n[c], frames.n[c]};
  }
  e.model_rms_x_arcsec = std::sqrt(res.global().x());
  e.model_rms_y_arcsec = std::sqrt(res.global().y());
  e.frame_rms_x_arcsec = std::sqrt(frame_global.x());
  e.frame_rms_y_arcsec = std::sqrt(frame_global.y());
  e.sigma_x_arcsec = std::sqrt(sigma_global.x());
  e.sigma_y_arcsec = std::sqrt(sigma_global.y());
  return e;
}

void append_star_sigma(std::vector<std::uint8_t>& table, const StarSigmaEstimate& e, const std::string& table_name) {
  std::vector<double> sx, sy;
  for (const StarSigmaCell& c : e.cells) {
    sx.push_back(c.sigma_x_arcsec);
    sy.push_back(c.sigma_y_arcsec);
  }
  std::size_t size = table.size();
  table.resize(size + common::sigma_block_size(e.cells.size()));
  const common::EncodeError err = common::append_sigma_block(table.data(), size, table.size(), sx.data(), sy.data());
  table.resize(size);
  if (err != common::EncodeError::kNone) {
    throw std::runtime_error(table_name + ": the star weights cannot be written: " + common::encode_error_name(err) +
                             " (a σ of 256 arcsec or more, or a table that already has them)");
  }
}

nlohmann::json star_sigma_json(const StarSigmaEstimate& e) {
  nlohmann::json cells = nlohmann::json::array();
  for (const StarSigmaCell& c : e.cells) {
    cells.push_back({{"sigma_x_arcsec", c.sigma_x_arcsec},
                     {"sigma_y_arcsec", c.sigma_y_arcsec},
                     {"validation_points", c.validation_points},
                     {"frame_samples", c.frame_samples}});
  }
  return {{"method", "per cell: held-out residual mean square of the written table plus one frame's centroid scatter, "
                     "each pooled toward the whole field with 5 pseudo-samples"},
          {"validation_points", e.validation_points},
          {"frame_samples", e.frame_samples},
          {"model_rms_x_arcsec", e.model_rms_x_arcsec},
          {"model_rms_y_arcsec", e.model_rms_y_arcsec},
          {"frame_rms_x_arcsec", e.frame_rms_x_arcsec},
          {"frame_rms_y_arcsec", e.frame_rms_y_arcsec},
          {"sigma_x_arcsec", e.sigma_x_arcsec},
          {"sigma_y_arcsec", e.sigma_y_arcsec},
          {"cells", cells}};
}

}  // namespace starcal::ground
