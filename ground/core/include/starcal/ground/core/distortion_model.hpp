// The common face of every distortion model the fitter compares (the paper's Table 1):
// a correction ADDED to a measured centroid. A model implements
// DistortionModel and a ModelFitter (in ground/models/) and is listed once in
// ground/models/model_list.cpp; evaluation, cross-validation and the report
// then include it under methods.<name()>.
#pragma once

#include <memory>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "starcal/ground/core/residual_field.hpp"

namespace starcal::ground {

class DistortionModel {
 public:
  virtual ~DistortionModel() = default;
  /// The report key: "radial", "polynomial", "zone", "neural_net", ...
  virtual std::string_view name() const = 0;
  /// Δ (pixels) to add to the measured centroid (x, y).
  virtual Eigen::Vector2d correction(double x_px, double y_px) const = 0;
};

class ModelFitter {
 public:
  virtual ~ModelFitter() = default;
  virtual std::string_view name() const = 0;
  virtual std::string_view description() const = 0;
  /// Fits on the present nodes of the field. Must not depend on nodes with
  /// present == false (cross-validation leaves nodes out that way).
  virtual std::unique_ptr<DistortionModel> fit(const ResidualField& field) const = 0;
  /// Cross-validation without a validation set: 0 = leave one node out (one
  /// refit per node; right for models that are cheap to refit), k > 0 = k
  /// folds of interleaved nodes (k refits; for models whose training is
  /// expensive, so that the cost grows linearly with the nodes).
  virtual int cross_validation_folds() const { return 0; }
};

}  // namespace starcal::ground
