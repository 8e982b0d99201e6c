// The fitted calibration of one star tracker, as the ground fitter produces it
// and as the table writer packs it. Everything is in pixels of the centroider's
// frame unless a name says otherwise.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <vector>

#include "starcal/common/cell_flags.hpp"
#include "starcal/common/scurve_model.hpp"
#include "starcal/common/thermal_model.hpp"

namespace starcal::ground {

/// Pinhole interior orientation (the paper's eq. 4), pixels.
struct Intrinsics {
  double f_px = 0.0;
  double x0_px = 0.0;
  double y0_px = 0.0;
};

/// Turntable-to-sensor alignment A = Rz(phi3) Ry(phi2) Rx(phi1) (the paper's eq. 1), radians.
struct Alignment {
  double phi1 = 0.0;
  double phi2 = 0.0;
  double phi3 = 0.0;
};

/// Global 3rd-order polynomial of the paper's eq. 7, evaluated in normalised
/// coordinates xn = (x - centre_x) * inv_scale, yn = (y - centre_y) * inv_scale
/// (centre = principal point, scale so that the mesh spans about [-1, 1]).
/// Monomial order k = 0..8: xn, yn, xn², xn·yn, yn², xn³, xn²·yn, xn·yn², yn³.
/// Δx = Σ rx[k]·m_k, Δy = Σ ry[k]·m_k, in pixels, ADDED to the measured centroid.
struct PolynomialModel {
  double centre_x = 0.0;
  double centre_y = 0.0;
  double inv_scale = 1.0;
  std::array<double, 9> rx{};
  std::array<double, 9> ry{};
};

/// Per-cell flags (bit set), defined with the packed table's format.
using common::CellFlag;
using common::kCellDisabled;
using common::kCellSynthesizedCorner;

/// The net zone-division mesh (the paper's §1.2, eq. 8).
///
/// Nodes are the averaged calibration centroids (actual, measured coordinates),
/// ordered so that column index i grows with x_px and row index j grows with
/// y_px; node (i, j) is at index j*nx + i. The fitter reorders/transposes the
/// turntable lattice as needed to make that true.
///
/// Cell (i, j), i < nx-1, j < ny-1, has corners (i,j), (i+1,j), (i,j+1), (i+1,j+1).
/// Its bilinear term, in the local well-conditioned form of the same function
/// space as eq. 8's [x y xy 1]·G:
///   s = (x - node(i,j).x) * inv_cell_size,  t = (y - node(i,j).y) * inv_cell_size
///   Δx_cell = gx[0] + gx[1]·s + gx[2]·t + gx[3]·s·t      (likewise gy)
/// It passes exactly through the post-polynomial residual at the 4 corners.
/// The total correction is polynomial + cell term.
struct ZoneMesh {
  int nx = 0;
  int ny = 0;
  std::vector<double> node_x;            ///< nx*ny
  std::vector<double> node_y;            ///< nx*ny
  std::vector<std::uint8_t> node_synthesized;  ///< nx*ny, 1 where the node was missing
  double inv_cell_size = 1.0;
  std::vector<std::array<double, 4>> gx;  ///< (nx-1)*(ny-1), index j*(nx-1)+i
  std::vector<std::array<double, 4>> gy;
  std::vector<std::uint8_t> cell_flags;   ///< CellFlag bits, per cell
};

/// Everything the packed table needs, and what `fit` found.
struct CalibrationModel {
  int detector_width_px = 1024;   ///< valid centroids: -0.5 <= x < width-0.5 (pixel centres at integers)
  int detector_height_px = 1024;
  Intrinsics intrinsics;
  Alignment alignment;
  PolynomialModel polynomial;
  ZoneMesh mesh;
  /// Pixel-phase (S-curve) correction, applied to every centroid before the
  /// polynomial and the zone term; absent when no sub-pixel scan was fitted
  /// (the table is then format version 1, as before).
  std::optional<starcal::common::ScurveModel> scurve;
  /// Temperature model of the optics (intrinsics and polynomial are then
  /// those at its reference temperature); absent when the campaign has one
  /// plateau or no temperature column.
  std::optional<starcal::common::ThermalModel> thermal;
};

}  // namespace starcal::ground
