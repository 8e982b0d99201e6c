#include "starcal/ground/fit/opencv_choice.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <cstdio>

#include "starcal/ground/fit/fit_plots.hpp"
#include "starcal/ground/fit/fit_report.hpp"

namespace starcal::ground {

OpenCvChoice choose_opencv_model(const CalibrationFit& fit) {
  OpenCvChoice c;
  for (int n : kOpenCvModels) {
    const std::string name = opencv_model_name(n);
    const auto* model = dynamic_cast<const OpenCvDistortion*>(fit.fitted(name));
    const MethodResult* method = fit.method(name);
    if (model == nullptr || method == nullptr) continue;
    c.candidates.push_back({n, method, model, 0.0, false});
    c.by_3sigma = c.by_3sigma && method->validation.has_3sigma();
  }
  if (c.candidates.empty()) return c;
  // A fit that diverged (a figure that is not finite) is never the best.
  double best = std::numeric_limits<double>::infinity();
  for (OpenCvCandidate& o : c.candidates) {
    const AxisFigures& v = o.method->validation;
    o.held_out_arcsec = c.by_3sigma ? v.x_3sigma_arcsec + v.y_3sigma_arcsec : v.x_max_arcsec + v.y_max_arcsec;
    if (std::isfinite(o.held_out_arcsec)) best = std::min(best, o.held_out_arcsec);
  }
  bool found = false;
  for (std::size_t k = 0; k < c.candidates.size(); ++k) {
    OpenCvCandidate& o = c.candidates[k];
    o.within_tolerance = o.held_out_arcsec <= (1.0 + kOpenCvChoiceTolerance) * best;
    if (!found && o.within_tolerance) c.chosen_index = k;
    found = found || o.within_tolerance;
  }
  return c;
}

nlohmann::json opencv_camera_report(const CalibrationFit& fit, const std::string& path) {
  const OpenCvChoice c = choose_opencv_model(fit);
  const OpenCvCandidate* chosen = c.chosen();
  if (chosen == nullptr) return nullptr;
  const OpenCvCamera& cam = chosen->model->camera();
  nlohmann::json candidates = nlohmann::json::array();
  for (const OpenCvCandidate& o : c.candidates) {
    const double k = opencv_max_abs_coefficient(o.model->camera());
    candidates.push_back({{"coefficients", o.coefficients},
                          {"method", opencv_model_name(o.coefficients)},
                          {"held_out_arcsec", o.held_out_arcsec},
                          {"validation", figures_json(o.method->validation)},
                          {"within_tolerance", o.within_tolerance},
                          {"max_abs_coefficient", k},
                          {"degenerate", k > kOpenCvDegenerateCoefficient}});
  }
  const std::string figure = c.by_3sigma ? "x + y 3 sigma" : "x + y largest |error| (fewer than 10 held-out points)";
  return {{"path", path.empty() ? nlohmann::json(nullptr) : nlohmann::json(path)},
          {"model", chosen->coefficients},
          {"method", opencv_model_name(chosen->coefficients)},
          {"chosen_by", c.candidates.size() > 1 ? "held_out" : "requested"},
          {"rule", "the fewest coefficients whose held-out figure (" + figure + ", " + fit.validation_kind +
                       ") is within 10 % of the best candidate's"},
          {"candidates", candidates},
          {"coefficients", cam.coefficients},
          {"fx_px", cam.fx}, {"fy_px", cam.fy}, {"cx_px", cam.cx}, {"cy_px", cam.cy},
          {"distortion", cam.dist},
          {"train_rms_px", cam.train_rms_px},
          {"lm_iterations", cam.lm_iterations},
          {"max_abs_coefficient", opencv_max_abs_coefficient(cam)},
          {"degenerate", opencv_max_abs_coefficient(cam) > kOpenCvDegenerateCoefficient}};
}

std::string opencv_summary_text(const CalibrationFit& fit) {
  const OpenCvChoice c = choose_opencv_model(fit);
  const OpenCvCandidate* chosen = c.chosen();
  if (chosen == nullptr) return "";
  char b[400];
  std::string o = "OpenCV camera: ";
  o += opencv_model_name(chosen->coefficients);
  o += c.candidates.size() > 1 ? " (the fewest coefficients within 10 % of the best held-out figure), validation 3 sigma"
                               : " (as requested), validation 3 sigma";
  for (std::size_t n = 0; n < c.candidates.size(); ++n) {
    o += n == 0 ? " " : "; ";
    o += std::to_string(c.candidates[n].coefficients);
    o += ": ";
    o += figures_with_max_text(c.candidates[n].method->validation);
  }
  o += " arcsec\n";
  const double k = opencv_max_abs_coefficient(chosen->model->camera());
  if (k > kOpenCvDegenerateCoefficient) {
    std::snprintf(b, sizeof b,
                  "warning: the OpenCV camera is degenerate (|coefficient| up to %.3g): its %d coefficients cancel "
                  "each other on these %zu nodes; trust it only where methods.%s was validated, or use fewer "
                  "coefficients or more nodes\n",
                  k, chosen->coefficients, fit.train_points.size(), opencv_model_name(chosen->coefficients).c_str());
    o += b;
  }
  return o;
}

}  // namespace starcal::ground
