// The recalibration report (recal_report.hpp).
#include "starcal/ground/recal/recal_report.hpp"

#include <cmath>
#include <cstdio>

#include "starcal/common/table_header.hpp"

namespace starcal::ground {

namespace {

nlohmann::json se_or_null(const OpticsFit& f, int k) {
  if (!f.free[static_cast<std::size_t>(k)]) return nullptr;
  return std::sqrt(f.covariance(k, k));
}

nlohmann::json correlation_json(const OpticsFit& f) {
  nlohmann::json order = nlohmann::json::array(), m = nlohmann::json::array();
  for (int a = 0; a < 4; ++a) {
    if (!f.free[static_cast<std::size_t>(a)]) continue;
    order.push_back(f.names[static_cast<std::size_t>(a)]);
    nlohmann::json row = nlohmann::json::array();
    for (int b = 0; b < 4; ++b) {
      if (!f.free[static_cast<std::size_t>(b)]) continue;
      const double d = std::sqrt(f.covariance(a, a) * f.covariance(b, b));
      row.push_back(d > 0.0 ? f.covariance(a, b) / d : 0.0);
    }
    m.push_back(row);
  }
  return {{"order", order}, {"matrix", m}};
}

nlohmann::json figures_json(const HoldoutFigures& h) {
  return {{"x_3sigma_arcsec", h.x_3sigma_arcsec}, {"y_3sigma_arcsec", h.y_3sigma_arcsec},
          {"x_rms_arcsec", h.x_rms_arcsec},       {"y_rms_arcsec", h.y_rms_arcsec},
          {"stars", h.stars}};
}

nlohmann::json fold_focal_lengths(const RecalibrationResult& r) {
  nlohmann::json out = nlohmann::json::array();
  for (const OpticsDelta& c : r.holdout.fold_changes) out.push_back(r.base_f + c.df_px);
  return out;
}

nlohmann::json rows_json(const RecalibrationResult& r) {
  std::size_t used = 0, skipped_rows = 0;
  for (const StarFrame& f : r.screening.frames) used += f.rows.size();
  for (const StarFrame& f : r.screening.skipped) skipped_rows += f.rows.size();
  nlohmann::json rejected = nlohmann::json::array();
  for (const RejectedStar& s : r.screening.rejected) {
    const StarRow& row = r.observations.rows[s.row];
    rejected.push_back({{"file", r.observations.files[row.file]}, {"line", row.line}, {"frame", row.frame},
                        {"residual_arcsec", s.residual_rad * 206264.80624709636}});
  }
  return {{"read", r.observations.rows.size()},         {"used", used},
          {"rejected", r.screening.rejected.size()},    {"in_skipped_frames", skipped_rows},
          {"frames_read", r.frames_read.size()},        {"frames_used", r.screening.frames.size()},
          {"frames_skipped", r.screening.skipped.size()}, {"rejected_stars", rejected},
          {"rejection_rule", "per frame: attitude fit, the star farthest off dropped while beyond 5 sigma (first the "
                             "frame's own robust sigma, then the robust sigma pooled over all frames), refit; never "
                             "within 0.1 px; frames left with fewer than 4 stars are skipped"}};
}

nlohmann::json optics_json(const RecalibrationResult& r) {
  const OpticsFit& f = r.fit;
  const OpticsDelta& c = f.change;
  nlohmann::json pp_se = f.free[1] ? nlohmann::json::array({std::sqrt(f.covariance(1, 1)), std::sqrt(f.covariance(2, 2))})
                                   : nlohmann::json(nullptr);
  return {
      {"focal_length_px", {{"before", r.base_f}, {"after", r.base_f + c.df_px}, {"standard_error", se_or_null(f, 0)}}},
      {"principal_point_px",
       {{"before", {r.base_x0, r.base_y0}}, {"after", {r.base_x0 + c.dx0_px, r.base_y0 + c.dy0_px}}, {"standard_error", pp_se}}},
      {"radial_px", {{"before", 0.0}, {"after", c.radial_px}, {"standard_error", se_or_null(f, 3)}}},
      {"focal_change_ppm", 1e6 * c.df_px / r.base_f},
  };
}

}  // namespace

nlohmann::json recalibration_report(const RecalibrationResult& r, const RecalReportContext& ctx) {
  nlohmann::json j;
  j["schema_version"] = kReportSchemaVersion;
  j["starcal_version"] = std::string(starcal_version());
  j["generator"] = "starcal recalibrate " + std::string(starcal_version());
  j["command_line"] = ctx.command_line;
  j["created_utc"] = utc_now_iso8601();
  nlohmann::json inputs = nlohmann::json::array();
  for (const auto& f : ctx.inputs) inputs.push_back(to_json(f));
  j["inputs"] = inputs;
  j["base_table"] = r.from_table ? table_facts_json(ctx.base_table_path, r.base_table) : nlohmann::json(nullptr);
  j["table"] = table_facts_json(ctx.table_path, r.new_table);
  j["plots_dir"] = ctx.plots_dir.empty() ? nlohmann::json(nullptr) : nlohmann::json(ctx.plots_dir);
  nlohmann::json rc = optics_json(r);
  rc["start"] = r.from_table ? "table" : "nominal_pinhole";
  rc["model"] = "L = normalize(-(x' + k*xn*rho2 - (x0 + dx0)), -(y' + k*yn*rho2 - (y0 + dy0)), f + df) on the base "
                "table's corrected centroid (x', y'); rho2 = xn^2 + yn^2 in the base polynomial's normalised coordinates";
  rc["free"] = nlohmann::json::array();
  for (int k = 0; k < 4; ++k) {
    if (r.fit.free[static_cast<std::size_t>(k)]) rc["free"].push_back(r.fit.names[static_cast<std::size_t>(k)]);
  }
  rc["correlation"] = correlation_json(r.fit);
  rc["aberration_corrected"] = r.place.aberration;
  rc["refraction_corrected"] = r.place.refraction;
  rc["proper_motion_applied"] = r.place.proper_motion;
  rc["rows"] = rows_json(r);
  rc["fit"] = {{"solver", "Levenberg-Marquardt (Eigen), every frame's attitude re-solved in closed form (SVD)"},
               {"lm_status", r.fit.lm_status},
               {"iterations", r.fit.iterations},
               {"rms_arcsec", r.fit.rms_rad * 206264.80624709636},
               {"standard_errors_definition", "sqrt of the diagonal of s^2 (J^T J)^-1, s^2 = residual sum of squares / "
                                              "(2 stars - free parameters - 3 frames)"}};
  rc["holdout"] = {{"folds", r.holdout.folds},
                   {"scheme", "k-fold by frame: frame k is scored in fold k mod folds with the change fitted on the other "
                              "folds' frames; residuals after each frame's own attitude"},
                   {"fold_focal_length_px", fold_focal_lengths(r)},
                   {"before", figures_json(r.holdout.before)},
                   {"after", figures_json(r.holdout.after)}};
  if (r.separate) {
    rc["scored_files"] = {{"frames_used", r.separate->frames_used},
                          {"frames_skipped", r.separate->frames_skipped},
                          {"rejected", r.separate->rejected},
                          {"before", figures_json(r.separate->before)},
                          {"after", figures_json(r.separate->after)}};
  } else {
    rc["scored_files"] = nullptr;
  }
  rc["warnings"] = r.warnings;
  j["recalibration"] = rc;
  return j;
}

std::string recalibration_summary(const RecalibrationResult& r) {
  char buf[640];
  const OpticsFit& f = r.fit;
  std::snprintf(buf, sizeof buf,
                "recalibrate: %zu frames (%zu skipped), %zu stars used, %zu rejected\n"
                "  focal length %.4f -> %.4f px (SE %.4f, %+.1f ppm)\n"
                "  principal point (%.3f, %.3f) -> (%.3f, %.3f) px (SE %.3f, %.3f)\n"
                "  radial %.4f px (SE %.4f)\n"
                "  held out (%d folds by frame), 3 sigma x/y: before %.2f/%.2f arcsec, after %.2f/%.2f arcsec\n",
                r.screening.frames.size(), r.screening.skipped.size(), r.holdout.before.stars, r.screening.rejected.size(),
                r.base_f, r.base_f + f.change.df_px, std::sqrt(f.covariance(0, 0)), 1e6 * f.change.df_px / r.base_f,
                r.base_x0, r.base_y0, r.base_x0 + f.change.dx0_px, r.base_y0 + f.change.dy0_px,
                std::sqrt(f.covariance(1, 1)), std::sqrt(f.covariance(2, 2)), f.change.radial_px,
                std::sqrt(f.covariance(3, 3)), r.holdout.folds, r.holdout.before.x_3sigma_arcsec,
                r.holdout.before.y_3sigma_arcsec, r.holdout.after.x_3sigma_arcsec, r.holdout.after.y_3sigma_arcsec);
  return buf;
}

}  // namespace starcal::ground
