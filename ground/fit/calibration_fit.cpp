#include "starcal/ground/fit/calibration_fit.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "starcal/ground/core/geometry.hpp"
#include "starcal/ground/models/standard_models.hpp"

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

CalibrationFit fit_calibration(const Campaign& campaign, const std::vector<TurntablePoint>* validation,
                               const FitOptions& opt) {
  CalibrationFit fit;
  fit.campaign = campaign;
  fit.stars = opt.stars;
  if (opt.stars < 1) throw std::invalid_argument("fit: --stars must be at least 1");
  for (const auto& n : campaign.nodes) {
    if (n.present && !(n.x_px >= -0.5 && n.x_px < opt.detector_width_px - 0.5 && n.y_px >= -0.5 &&
                       n.y_px < opt.detector_height_px - 0.5)) {
      throw std::runtime_error(campaign.source + ":" + std::to_string(n.first_line) + ": node centroid (" +
                               std::to_string(n.x_px) + ", " + std::to_string(n.y_px) + ") lies off the " +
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
  fit.interior = fit_interior_orientation(obs);
  if (!fit.interior.converged) {
    throw std::runtime_error(campaign.source + ":0: the pinhole/alignment fit did not converge (" +
                             fit.interior.lm_status_text + "); nothing written");
  }
  // Step 3: the residual field at every node.
  fit.field = compute_residual_field(campaign, fit.interior.intrinsics, fit.interior.alignment);
  for (const auto& n : fit.field.nodes) {
    if (n.present) fit.train_points.push_back({n.azimuth_deg, n.elevation_deg, n.x_px, n.y_px});
  }
  // Every model on all nodes.
  std::vector<std::shared_ptr<const ModelFitter>> fitters;
  for (auto& f : model_fitters()) {
    bool wanted = opt.methods.empty();
    for (const auto& name : opt.methods) wanted = wanted || f->name() == name;
    if (wanted) fitters.push_back(std::move(f));
  }
  for (const auto& f : fitters) fit.models.push_back(f->fit(fit.field));
  fit.model = fit_zone_model(fit.field, &fit.mesh_build);
  fit.model.detector_width_px = opt.detector_width_px;
  fit.model.detector_height_px = opt.detector_height_px;
  const Intrinsics& in = fit.interior.intrinsics;
  const Alignment& al = fit.interior.alignment;
  for (std::size_t k = 0; k < fitters.size(); ++k) {
    MethodResult r;
    r.name = std::string(fitters[k]->name());
    r.description = std::string(fitters[k]->description());
    r.train_errors = angle_errors(*fit.models[k], in, al, fit.train_points);
    r.train = three_sigma(r.train_errors);
    fit.methods.push_back(std::move(r));
  }
  // §1.3 on points that were not fitted.
  if (validation != nullptr) {
    fit.validation_kind = "validation_set";
    for (const auto& p : *validation) fit.validation_points.push_back({p.azimuth_deg, p.elevation_deg, p.x_px, p.y_px});
    for (std::size_t k = 0; k < fitters.size(); ++k) {
      fit.methods[k].validation_errors = angle_errors(*fit.models[k], in, al, fit.validation_points);
    }
  } else {
    fit.validation_kind = "cross_validation";
    fit.validation_points = fit.train_points;
    for (auto& m : fit.methods) m.validation_errors.reserve(fit.validation_points.size());
    ResidualField loo = fit.field;
    for (auto& node : loo.nodes) {
      if (!node.present) continue;
      node.present = false;
      const EvalPoint p{node.azimuth_deg, node.elevation_deg, node.x_px, node.y_px};
      for (std::size_t k = 0; k < fitters.size(); ++k) {
        const auto model = fitters[k]->fit(loo);
        fit.methods[k].validation_errors.push_back(angle_errors(*model, in, al, std::span<const EvalPoint>(&p, 1)).front());
      }
      node.present = true;
    }
  }
  for (auto& m : fit.methods) m.validation = three_sigma(m.validation_errors);
  for (const auto& p : fit.validation_points) {
    if (zone_correction(fit.model, p.x_px, p.y_px).extrapolated) ++fit.validation_extrapolated;
  }
  fit.jump = boundary_jump(fit.model, opt.boundary_samples_per_edge);
  if (const MethodResult* z = fit.method("zone")) {
    const double s = std::sqrt(static_cast<double>(opt.stars));
    fit.attitude_x_3sigma_arcsec = z->validation.x_3sigma_arcsec / s;
    fit.attitude_y_3sigma_arcsec = z->validation.y_3sigma_arcsec / s;
  }
  return fit;
}

}  // namespace starcal::ground
