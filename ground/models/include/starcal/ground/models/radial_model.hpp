// The radial distortion baseline of the paper's Table 1: odd radial terms about a
// distortion centre (fitted, starting at the principal point), no linear term
// (the focal length carries that):
//   Δ = (x − cx, y − cy)·(k1 r² + k2 r⁴ + k3 r⁶),  r = |(x − cx, y − cy)|·inv_scale.
#pragma once

#include <array>
#include <memory>
#include <string_view>

#include <Eigen/Core>

#include "starcal/ground/core/distortion_model.hpp"
#include "starcal/ground/core/residual_field.hpp"

namespace starcal::ground {

struct RadialModel {
  double centre_x = 0.0, centre_y = 0.0, inv_scale = 1.0;
  std::array<double, 3> k{};
};

Eigen::Vector2d radial_correction(const RadialModel& m, double x_px, double y_px);
RadialModel fit_radial(const ResidualField& field);

/// The radial model as one of the fitter's models (report key "radial").
class RadialDistortion final : public DistortionModel {
 public:
  explicit RadialDistortion(RadialModel m) : model_(m) {}
  std::string_view name() const override { return "radial"; }
  Eigen::Vector2d correction(double x, double y) const override;
  const RadialModel& model() const { return model_; }

 private:
  RadialModel model_;
};

class RadialFitter final : public ModelFitter {
 public:
  std::string_view name() const override { return "radial"; }
  std::string_view description() const override;
  std::unique_ptr<DistortionModel> fit(const ResidualField& field) const override;
  // Its centre is a Levenberg-Marquardt fit: 10 folds keep the cost linear in the nodes.
  int cross_validation_folds() const override { return 10; }
};

}  // namespace starcal::ground
