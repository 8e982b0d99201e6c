// The net zone-division model (seed §1.2, eq. 8): building the mesh from the
// residual field, and the ground's own evaluation of a CalibrationModel: the
// reference the flight runtime is tested against (1e-9 px in double), so the
// arithmetic is kept plain.
//
// Cell lookup (docs/design.md):
//  * inside: the first cell, in order j = 0.., i = 0.., whose quadrilateral
//    (corners (i,j), (i+1,j), (i+1,j+1), (i,j+1)) contains the point; the test
//    is exact: the four edge cross products are all >= 0 or all <= 0.
//  * outside every cell: extrapolated = true, and the cell is chosen by
//    clamping the lattice index: column i = the number of interior node
//    columns c = 1..nx-2 whose mean x (mean over j of node_x) is <= x, and
//    row j likewise from the mean y of the interior node rows. (So a point
//    left of column 1 uses cell column 0, right of column nx-2 uses nx-2.)
//  * the correction is polynomial(x, y) + the cell's bilinear term exactly as
//    calibration_model.hpp defines it; a kCellDisabled cell adds nothing.
#pragma once

#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "starcal/ground/core/calibration_model.hpp"
#include "starcal/ground/core/residual_field.hpp"

namespace starcal::ground {

struct ZoneCorrection {
  double dx = 0.0, dy = 0.0;  ///< total correction, pixels (polynomial + cell term)
  int cell_i = 0, cell_j = 0;
  bool extrapolated = false;  ///< outside the node mesh: border cell by clamped index
  std::uint8_t cell_flags = 0;
};

ZoneCorrection zone_correction(const CalibrationModel& model, double x_px, double y_px);

/// The cell's bilinear term alone (no polynomial), for the cell (i, j) whatever the point.
Eigen::Vector2d cell_term(const ZoneMesh& mesh, int i, int j, double x_px, double y_px);

/// True when (x, y) lies in cell (i, j)'s quadrilateral (edges included).
bool cell_contains(const ZoneMesh& mesh, int i, int j, double x_px, double y_px);

/// How the turntable lattice (ia, ie) maps onto the mesh (i ↑ x, j ↑ y),
/// found from the data: which lattice axis moves the centroid along x, and the signs.
struct MeshOrientation {
  bool transpose = false;  ///< true: elevation index → i, azimuth index → j
  bool flip_i = false;
  bool flip_j = false;
};

/// Where the zone mesh came from, for the report.
struct MeshBuild {
  MeshOrientation orientation;
  std::vector<int> synthesized_nodes;  ///< lattice node indices (ia * n_el + ie)
  std::vector<int> disabled_cells;     ///< cell indices j*(nx-1)+i (degenerate quadrilaterals)
};

MeshOrientation find_mesh_orientation(const ResidualField& field);

/// Lattice node index (ia * n_el + ie) of mesh node (i, j).
int lattice_index(const ResidualField& field, const MeshOrientation& o, int i, int j);

/// The measured pixel whose ideal point is (ideal_x, ideal_y) under the
/// polynomial: x + poly(x) = ideal (the node a missing node would have had
/// with zero post-polynomial residual).
Eigen::Vector2d synthesize_node(const PolynomialModel& poly, double ideal_x, double ideal_y);

/// The mesh of eq. 8 over all lattice nodes: present nodes at their measured
/// centroid; missing nodes synthesised (synthesize_node), their cells flagged
/// kCellSynthesizedCorner. Each cell's term passes exactly through the
/// post-polynomial residual at its 4 corners.
ZoneMesh build_zone_mesh(const ResidualField& field, const PolynomialModel& poly, MeshBuild* info = nullptr);

}  // namespace starcal::ground
