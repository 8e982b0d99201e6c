// The common face of every distortion model the fitter compares (seed Table 1):
// a correction ADDED to a measured centroid (SPEC §2). A new model (e.g. the
// neural network of issue 6) implements DistortionModel and a ModelFitter, and
// registers the fitter once; evaluation, cross-validation and the report then
// include it under methods.<name()>.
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
};

/// The fitters the fitter runs, in report order: radial, polynomial, zone,
/// then every fitter added with register_model_fitter().
std::vector<std::shared_ptr<const ModelFitter>> model_fitters();
/// Adds a fitter (e.g. from a static initializer of the file that defines it).
void register_model_fitter(std::shared_ptr<const ModelFitter> fitter);

}  // namespace starcal::ground
