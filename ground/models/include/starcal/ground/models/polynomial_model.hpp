// The global 3rd-order polynomial of the paper's eq. 7 in normalised coordinates
// (the struct is PolynomialModel in core/calibration_model.hpp, because the table stores it).
#pragma once

#include <array>
#include <memory>
#include <string_view>

#include <Eigen/Core>

#include "starcal/ground/core/calibration_model.hpp"
#include "starcal/ground/core/distortion_model.hpp"
#include "starcal/ground/core/residual_field.hpp"

namespace starcal::ground {

/// The 9 monomials xn, yn, xn², xn·yn, yn², xn³, xn²·yn, xn·yn², yn³ (eq. 7, misprint fixed).
std::array<double, 9> polynomial_monomials(double xn, double yn);

/// Δ of the polynomial at the measured centroid (x, y), pixels.
Eigen::Vector2d polynomial_correction(const PolynomialModel& p, double x_px, double y_px);

/// Linear least squares of eq. 7 on the present nodes; centre = principal
/// point, inv_scale = 1 / (largest distance of a present node from it).
PolynomialModel fit_polynomial(const ResidualField& field);

/// The same least squares in a given normalisation (its centre and
/// inv_scale are kept): comparable coefficients across fields, e.g. the
/// plateaus of a temperature model.
PolynomialModel fit_polynomial_in(const ResidualField& field, const PolynomialModel& normalisation);

/// The global polynomial alone as one of the fitter's models (report key "polynomial").
class PolynomialDistortion final : public DistortionModel {
 public:
  explicit PolynomialDistortion(PolynomialModel m) : model_(m) {}
  std::string_view name() const override { return "polynomial"; }
  Eigen::Vector2d correction(double x, double y) const override;
  const PolynomialModel& model() const { return model_; }

 private:
  PolynomialModel model_;
};

class PolynomialFitter final : public ModelFitter {
 public:
  std::string_view name() const override { return "polynomial"; }
  std::string_view description() const override;
  std::unique_ptr<DistortionModel> fit(const ResidualField& field) const override;
};

}  // namespace starcal::ground
