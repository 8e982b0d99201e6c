// The residual field at every node (seed eq. 5, SPEC §3 step 3): what every
// distortion model is fitted to.
#pragma once

#include <vector>

#include "starcal/ground/core/calibration_model.hpp"
#include "starcal/ground/core/campaign.hpp"

namespace starcal::ground {

struct NodeResidual {
  int ia = 0, ie = 0;  ///< turntable lattice indices
  double azimuth_deg = 0.0, elevation_deg = 0.0;
  bool present = false;      ///< a measured node (false: missing, or left out for cross-validation)
  double x_px = 0.0, y_px = 0.0;          ///< measured (averaged) centroid
  double ideal_x_px = 0.0, ideal_y_px = 0.0;  ///< eq. 4 with the fitted parameters
  double dx_px = 0.0, dy_px = 0.0;        ///< Δ = ideal − actual (eq. 5)
};

struct ResidualField {
  Intrinsics intrinsics;
  Alignment alignment;
  int n_az = 0, n_el = 0;
  std::vector<NodeResidual> nodes;  ///< index ia * n_el + ie; ideal point set for every node
  std::size_t present_count() const;
};

ResidualField compute_residual_field(const Campaign& c, const Intrinsics& in, const Alignment& a);

}  // namespace starcal::ground
