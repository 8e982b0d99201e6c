#include "starcal/ground/fit/calibration_fit.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "starcal/ground/core/geometry.hpp"
#include "starcal/ground/models/model_list.hpp"
#include "starcal/ground/models/zone_model.hpp"
#include "starcal/ground/models/opencv_camera.hpp"

namespace starcal::ground {

const MethodResult* CalibrationFit::method(std::string_view name) const {
  for (const auto& m : methods) {
    if (m.name == name) return &m;
  }
  return nullptr;
}

const DistortionModel* CalibrationFit::fitted(std::string_view name) const {
  for (const auto& m : models) {
    if (m->name() == name) return m.get();
  }
  return nullptr;
}

void CalibrationFit::set_table_method(const std::string& name) {
  table_method = name;
  if (const MethodResult* m = method(name)) {
    const double s = std::sqrt(static_cast<double>(stars));
    attitude_x_3sigma_arcsec = m->validation.x_3sigma_arcsec / s;
    attitude_y_3sigma_arcsec = m->validation.y_3sigma_arcsec / s;
  }
}

namespace {

std::vector<std::shared_ptr<const ModelFitter>> selected_fitters(const std::vector<std::string>& names) {
  std::vector<std::shared_ptr<const ModelFitter>> all = model_fitters();
  for (const auto& name : names) {
    bool known = false;
    for (const auto& f : all) known = known || f->name() == name;
    if (!known) {
      std::string list;
      for (const auto& f : all) list += (list.empty() ? "" : ", ") + std::string(f->name());
      throw std::invalid_argument("fit: --methods: unknown method '" + name + "' (known: " + list + ")");
    }
  }
  std::vector<std::shared_ptr<const ModelFitter>> out;
  for (auto& f : all) {
    bool wanted = names.empty() || f->name() == "zone" || f->name() == "polynomial";
    for (const auto& name : names) wanted = wanted || f->name() == name;
    if (wanted) out.push_back(std::move(f));
  }
  return out;
}

// Validation errors at the present nodes of `field` (in their order), each
// from a model fitted without it: one refit per node (folds = 0), or one per
// fold of interleaved nodes (node p in fold p mod folds).
std::vector<Eigen::Vector2d> cross_validate(const ModelFitter& fitter, const ResidualField& field, const Intrinsics& in,
                                            const Alignment& al, int& folds,
                                            const std::function<void(std::size_t, std::size_t)>& progress) {
  std::vector<std::size_t> present;
  for (std::size_t i = 0; i < field.nodes.size(); ++i) {
    if (field.nodes[i].present) present.push_back(i);
  }
  const std::size_t n = present.size();
  const int asked = fitter.cross_validation_folds();
  const std::size_t k = asked <= 0 ? n : std::min<std::size_t>(static_cast<std::size_t>(asked), n);
  folds = asked <= 0 || k == n ? 0 : static_cast<int>(k);
  std::vector<Eigen::Vector2d> errors(n, Eigen::Vector2d::Zero());
  ResidualField loo = field;
  for (std::size_t fold = 0; fold < k; ++fold) {
    progress(fold, k);
    std::vector<EvalPoint> held;
    for (std::size_t p = fold; p < n; p += k) {
      auto& node = loo.nodes[present[p]];
      node.present = false;
      held.push_back({node.azimuth_deg, node.elevation_deg, node.x_px, node.y_px});
    }
    const auto model = fitter.fit(loo);
    const auto e = angle_errors(*model, in, al, held);
    for (std::size_t p = fold, q = 0; p < n; p += k, ++q) {
      errors[p] = e[q];
      loo.nodes[present[p]].present = true;
    }
  }
  progress(k, k);
  return errors;
}

}  // namespace

FittedMethod fit_method(const ModelFitter& fitter, const ResidualField& field, const std::vector<EvalPoint>& train_points,
                        const std::vector<EvalPoint>* validation_points,
                        const std::function<void(std::string_view, std::size_t, std::size_t)>& progress) {
  FittedMethod out;
  MethodResult& r = out.result;
  r.name = std::string(fitter.name());
  r.description = std::string(fitter.description());
  out.model = fitter.fit(field);
  const Intrinsics& in = field.intrinsics;
  const Alignment& al = field.alignment;
  r.train_errors = angle_errors(*out.model, in, al, train_points);
  r.train = three_sigma(r.train_errors);
  // §1.3 on points that were not fitted.
  if (validation_points != nullptr) {
    r.validation_errors = angle_errors(*out.model, in, al, *validation_points);
  } else {
    r.validation_errors = cross_validate(fitter, field, in, al, r.cross_validation_folds,
                                         [&](std::size_t done, std::size_t total) {
                                           if (progress) progress("cross-validate " + r.name, done, total);
                                         });
  }
  r.validation = three_sigma(r.validation_errors);
  return out;
}

CalibrationFit fit_calibration(const Campaign& campaign, const std::vector<TurntablePoint>* validation,
                               const FitOptions& opt) {
  CalibrationFit fit;
  fit.campaign = campaign;
  fit.stars = opt.stars;
  if (opt.stars < 1) throw std::invalid_argument("fit: --stars must be at least 1");
  for (const auto& n : campaign.nodes) {
    if (n.present && !(n.x_px >= -0.5 && n.x_px < opt.detector_width_px - 0.5 && n.y_px >= -0.5 &&
                       n.y_px < opt.detector_height_px - 0.5)) {
      char xy[64];  // %.6g: a 1e300 centroid is one short number, not 300 digits
      std::snprintf(xy, sizeof xy, "(%.6g, %.6g)", n.x_px, n.y_px);
      throw std::runtime_error(campaign.source + ":" + std::to_string(n.first_line) + ": node centroid " + xy +
                               " lies off the " +
                               std::to_string(opt.detector_width_px) + "x" + std::to_string(opt.detector_height_px) +
                               " detector (set the detector size)");
    }
  }
  // §1.1: the pinhole and alignment on the core.
  fit.core = select_core(campaign, opt.core_half_deg);
  std::vector<PinholeObservation> obs;
  for (int k : fit.core.node_indices) {
    const auto& n = campaign.nodes[static_cast<std::size_t>(k)];
    obs.push_back({n.azimuth_deg * kDegToRad, n.elevation_deg * kDegToRad, n.x_px, n.y_px});
  }
  try {
    fit.interior = fit_interior_orientation(obs);
  } catch (const std::runtime_error& e) {  // the solver does not know the file: name it
    throw std::runtime_error(campaign.source + ": " + e.what() + "; nothing written");
  }
  if (!fit.interior.converged) {
    throw std::runtime_error(campaign.source + ": the pinhole/alignment fit did not converge (" +
                             fit.interior.lm_status_text + "); nothing written");
  }
  // Step 3: the residual field at every node.
  fit.field = compute_residual_field(campaign, fit.interior.intrinsics, fit.interior.alignment);
  for (const auto& n : fit.field.nodes) {
    if (n.present) fit.train_points.push_back({n.azimuth_deg, n.elevation_deg, n.x_px, n.y_px});
  }
  // Every model on all nodes.
  std::vector<std::shared_ptr<const ModelFitter>> fitters = selected_fitters(opt.methods);
  for (int n : opt.opencv_models) {
    fitters.push_back(std::make_shared<OpenCvFitter>(opt.detector_width_px, opt.detector_height_px, n));
  }
  const auto progress = [&](std::string_view stage, std::size_t done, std::size_t total) {
    if (opt.progress) opt.progress(stage, done, total);
  };
  if (validation != nullptr) {
    fit.validation_kind = "validation_set";
    for (const auto& p : *validation) fit.validation_points.push_back({p.azimuth_deg, p.elevation_deg, p.x_px, p.y_px});
  } else {
    fit.validation_kind = "cross_validation";
    fit.validation_points = fit.train_points;
  }
  for (std::size_t k = 0; k < fitters.size(); ++k) {
    progress("fit " + std::string(fitters[k]->name()), k, fitters.size());
    FittedMethod m = fit_method(*fitters[k], fit.field, fit.train_points,
                                validation != nullptr ? &fit.validation_points : nullptr, progress);
    fit.models.push_back(std::move(m.model));
    fit.methods.push_back(std::move(m.result));
  }
  fit.model = fit_zone_model(fit.field, &fit.mesh_build);
  fit.model.detector_width_px = opt.detector_width_px;
  fit.model.detector_height_px = opt.detector_height_px;
  for (const auto& p : fit.validation_points) {
    if (zone_correction(fit.model, p.x_px, p.y_px).extrapolated) ++fit.validation_extrapolated;
  }
  fit.jump = boundary_jump(fit.model, opt.boundary_samples_per_edge);
  fit.set_table_method("zone");
  return fit;
}

}  // namespace starcal::ground
