// The three models of seed Table 1 that the fitter always runs, as
// DistortionModel implementations (distortion_model.hpp).
#pragma once

#include "starcal/ground/core/calibration_model.hpp"
#include "starcal/ground/core/distortion_model.hpp"
#include "starcal/ground/models/radial_model.hpp"
#include "starcal/ground/models/zone_model.hpp"

namespace starcal::ground {

class RadialDistortion final : public DistortionModel {
 public:
  explicit RadialDistortion(RadialModel m) : model_(m) {}
  std::string_view name() const override { return "radial"; }
  Eigen::Vector2d correction(double x, double y) const override;
  const RadialModel& model() const { return model_; }

 private:
  RadialModel model_;
};

class PolynomialDistortion final : public DistortionModel {
 public:
  explicit PolynomialDistortion(PolynomialModel m) : model_(m) {}
  std::string_view name() const override { return "polynomial"; }
  Eigen::Vector2d correction(double x, double y) const override;
  const PolynomialModel& model() const { return model_; }

 private:
  PolynomialModel model_;
};

/// Polynomial + per-cell bilinear term, evaluated with zone_correction().
class ZoneDistortion final : public DistortionModel {
 public:
  explicit ZoneDistortion(CalibrationModel m) : model_(std::move(m)) {}
  std::string_view name() const override { return "zone"; }
  Eigen::Vector2d correction(double x, double y) const override;
  const CalibrationModel& model() const { return model_; }

 private:
  CalibrationModel model_;
};

/// The zone model's CalibrationModel for a field (polynomial + mesh; detector
/// size left at its default, set by the caller).
CalibrationModel fit_zone_model(const ResidualField& field, MeshBuild* info = nullptr);

}  // namespace starcal::ground
