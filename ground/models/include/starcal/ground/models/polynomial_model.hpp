// The global 3rd-order polynomial of seed eq. 7 in normalised coordinates
// (SPEC §3 step 4; the struct is PolynomialModel in calibration_model.hpp).
#pragma once

#include <array>

#include <Eigen/Core>

#include "starcal/ground/core/calibration_model.hpp"
#include "starcal/ground/core/residual_field.hpp"

namespace starcal::ground {

/// The 9 monomials xn, yn, xn², xn·yn, yn², xn³, xn²·yn, xn·yn², yn³ (eq. 7, misprint fixed).
std::array<double, 9> polynomial_monomials(double xn, double yn);

/// Δ of the polynomial at the measured centroid (x, y), pixels.
Eigen::Vector2d polynomial_correction(const PolynomialModel& p, double x_px, double y_px);

/// Linear least squares of eq. 7 on the present nodes; centre = principal
/// point, inv_scale = 1 / (largest distance of a present node from it).
PolynomialModel fit_polynomial(const ResidualField& field);

}  // namespace starcal::ground
