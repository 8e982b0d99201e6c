// The whole ground calibration: campaign → core pinhole fit → residual
// field → every distortion model of model_list.hpp → evaluation.
#pragma once

#include <functional>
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
  int stars = 18;              ///< N of the attitude estimate (the paper's §1.3)
  int boundary_samples_per_edge = 10;
  int detector_width_px = 1024;
  int detector_height_px = 1024;
  /// Models to run, by name; empty: every model of model_fitters().
  /// zone and polynomial always run (the table is built from them); an
  /// unknown name is refused (std::invalid_argument naming the known ones).
  std::vector<std::string> methods;
  /// Also fit and evaluate OpenCV's camera models with these numbers of
  /// coefficients (kOpenCvModels: 5, 8, 12, 14; methods "opencv5" ...).
  std::vector<int> opencv_models;
  /// Called at each step of the fit (stage name, steps done, steps in the
  /// stage); may be empty. `fit` prints it on stderr once a fit runs long.
  std::function<void(std::string_view stage, std::size_t done, std::size_t total)> progress;
};

struct MethodResult {
  std::string name;
  std::string description;
  AxisFigures train;                      ///< on the nodes the model was fitted to
  AxisFigures validation;                 ///< validation set, or leave-one-node-out
  std::vector<Eigen::Vector2d> train_errors;       ///< radians, per train point
  std::vector<Eigen::Vector2d> validation_errors;  ///< radians, per validation point
  /// Without a validation set: 0 = leave-one-node-out, k = k-fold cross-validation.
  int cross_validation_folds = 0;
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
  /// The method that evaluates the written table ("zone"; `fit` sets
  /// "zone_scurve" or "zone_thermal" when the table carries more).
  std::string table_method = "zone";
  double attitude_x_3sigma_arcsec = 0.0;  ///< table_method's validation figure / √N
  double attitude_y_3sigma_arcsec = 0.0;

  /// Makes `name` the table's method and takes the attitude estimate from it.
  void set_table_method(const std::string& name);

  const MethodResult* method(std::string_view name) const;
  const DistortionModel* fitted(std::string_view name) const;
};

/// One model fitted to a residual field and evaluated under the field's
/// intrinsics and alignment: on `train_points`, and on `validation_points`
/// (or, when null, by cross-validation as the fitter asks).
struct FittedMethod {
  std::unique_ptr<DistortionModel> model;
  MethodResult result;
};
FittedMethod fit_method(const ModelFitter& fitter, const ResidualField& field, const std::vector<EvalPoint>& train_points,
                        const std::vector<EvalPoint>* validation_points,
                        const std::function<void(std::string_view, std::size_t, std::size_t)>& progress = {});

/// Runs the pipeline. `validation` may be null: then every model is
/// evaluated by cross-validation, leave one node out or k folds as its
/// fitter asks (ModelFitter::cross_validation_folds; the alignment and
/// interior orientation are kept; each model is refitted without the node,
/// the zone model synthesising the left-out node from its polynomial, so its
/// cross-validation figure is close to the polynomial's and pessimistic).
/// Throws std::runtime_error (nothing to write) when the LM fit does not
/// converge or a node lies off the detector.
CalibrationFit fit_calibration(const Campaign& campaign, const std::vector<TurntablePoint>* validation,
                               const FitOptions& options = {});

}  // namespace starcal::ground
