// The whole ground calibration of SPEC §3: campaign → core pinhole fit →
// residual field → every registered distortion model → evaluation.
#pragma once

#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "starcal/ground/core/calibration_model.hpp"
#include "starcal/ground/core/campaign.hpp"
#include "starcal/ground/core/distortion_model.hpp"
#include "starcal/ground/fit/evaluation.hpp"
#include "starcal/ground/core/interior_orientation.hpp"
#include "starcal/ground/core/residual_field.hpp"
#include "starcal/ground/models/zone_model.hpp"

namespace starcal::ground {

struct FitOptions {
  double core_half_deg = 3.0;  ///< |az|, |el| ≤ this for the pinhole fit (widened when too few nodes)
  int stars = 18;              ///< N of the attitude estimate (seed §1.3)
  int boundary_samples_per_edge = 10;
  int detector_width_px = 1024;
  int detector_height_px = 1024;
  /// Models to run, by name; empty: every registered model (model_fitters()).
  std::vector<std::string> methods;
};

struct MethodResult {
  std::string name;
  std::string description;
  AxisFigures train;                      ///< on the nodes the model was fitted to
  AxisFigures validation;                 ///< validation set, or leave-one-node-out
  std::vector<Eigen::Vector2d> train_errors;       ///< radians, per train point
  std::vector<Eigen::Vector2d> validation_errors;  ///< radians, per validation point
};

struct CalibrationFit {
  Campaign campaign;
  CoreSelection core;
  InteriorOrientationFit interior;
  ResidualField field;
  CalibrationModel model;   ///< what the table packs (zone: polynomial + mesh)
  MeshBuild mesh_build;
  std::vector<std::unique_ptr<DistortionModel>> models;  ///< fitted on all nodes, report order
  std::vector<MethodResult> methods;                     ///< same order
  std::string validation_kind;  ///< "validation_set" or "cross_validation"
  std::vector<EvalPoint> train_points;       ///< the present nodes
  std::vector<EvalPoint> validation_points;  ///< validation set, or the nodes (cross-validation)
  std::size_t validation_extrapolated = 0;   ///< validation points outside the zone mesh
  BoundaryJump jump;
  int stars = 18;
  double attitude_x_3sigma_arcsec = 0.0;  ///< zone validation figure / √N
  double attitude_y_3sigma_arcsec = 0.0;

  const MethodResult* method(std::string_view name) const;
  const DistortionModel* fitted(std::string_view name) const;
};

/// Runs the pipeline. `validation` may be null: then every model is
/// evaluated by leave-one-node-out cross-validation (the alignment and
/// interior orientation are kept; each model is refitted without the node,
/// the zone model synthesising the left-out node from its polynomial, so its
/// cross-validation figure is close to the polynomial's and pessimistic).
/// Throws std::runtime_error (nothing to write) when the LM fit does not
/// converge or a node lies off the detector.
CalibrationFit fit_calibration(const Campaign& campaign, const std::vector<TurntablePoint>* validation,
                               const FitOptions& options = {});

}  // namespace starcal::ground
