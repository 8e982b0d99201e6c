// The change of optics a recalibration from identified stars estimates, and
// how it acts on a star: on top of the base table's corrected centroid
// (x', y') and the base optics (f, x0, y0) of the star's frame,
//
//   rho2 = xn² + yn²,   xn, yn the base table's normalised coordinates
//   x''  = x' + k·xn·rho2,   y'' = y' + k·yn·rho2
//   L    = normalize( −(x'' − (x0 + Δx0)), −(y'' − (y0 + Δy0)), f + Δf )
//
// The radial term is written in the polynomial's own normalised coordinates
// (about its centre, the base principal point), so that the new table holds
// the change exactly: Δf, Δx0, Δy0 added to the stored f, x0, y0, and k
// added to the polynomial coefficients rx5, rx7 (xn³, xn·yn²) and ry6, ry8
// (xn²·yn, yn³) of the paper's eq. 7.
#pragma once

#include <Eigen/Core>

namespace starcal::ground {

struct OpticsDelta {
  double df_px = 0.0;      ///< Δf
  double dx0_px = 0.0;     ///< Δx0
  double dy0_px = 0.0;     ///< Δy0
  double radial_px = 0.0;  ///< k: px of radial displacement at rho2 = 1 (xn = 1)
};

/// One star after the base table (flight runtime, double): what the change
/// needs to make its vector.
struct BaseStar {
  double xc = 0.0, yc = 0.0;        ///< corrected centroid x', y', px
  double f = 0.0, x0 = 0.0, y0 = 0.0;  ///< base optics of the star's frame, px
  double xn = 0.0, yn = 0.0;        ///< normalised coordinates of the base polynomial (after its S-curve step)
};

/// The star vector (sensor frame) of the base star under the change.
inline Eigen::Vector3d recalibrated_vector(const BaseStar& s, const OpticsDelta& c) {
  const double rho2 = s.xn * s.xn + s.yn * s.yn;
  const double u = s.xc + c.radial_px * s.xn * rho2 - (s.x0 + c.dx0_px);
  const double v = s.yc + c.radial_px * s.yn * rho2 - (s.y0 + c.dy0_px);
  return Eigen::Vector3d(-u, -v, s.f + c.df_px).normalized();
}

}  // namespace starcal::ground
