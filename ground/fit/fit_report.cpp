#include "starcal/ground/fit/fit_report.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "starcal/ground/core/geometry.hpp"
#include "starcal/ground/fit/fit_plots.hpp"
#include "starcal/ground/fit/opencv_choice.hpp"

namespace starcal::ground {

namespace {

constexpr const char* kTooFewPoints = "fewer than 10 points: no 3 sigma figure";


/// "x / y" with the given printf format for each, or "n/a" when the set is too small.
std::string pair_text(const AxisFigures& f, double x, double y, const char* each_format) {
  if (!f.has_3sigma()) return "n/a";
  char fmt[32], b[96];
  std::snprintf(fmt, sizeof fmt, "%s / %s", each_format, each_format);
  std::snprintf(b, sizeof b, fmt, x, y);
  return b;
}

nlohmann::json node_ref(const ResidualField& f, int lattice_index) {
  const auto& n = f.nodes[static_cast<std::size_t>(lattice_index)];
  return {{"azimuth_deg", n.azimuth_deg}, {"elevation_deg", n.elevation_deg}, {"azimuth_index", n.ia},
          {"elevation_index", n.ie}};
}

void write_geometry(nlohmann::json& j, const Intrinsics& in, const Alignment& al, const InteriorOrientationFit& io) {
  j["intrinsics"] = {{"f_px", in.f_px}, {"x0_px", in.x0_px}, {"y0_px", in.y0_px}};
  j["alignment_rad"] = {{"phi1", al.phi1}, {"phi2", al.phi2}, {"phi3", al.phi3}};
  const auto& se = io.standard_error;
  j["standard_errors"] = {{"phi1_rad", se[0]}, {"phi2_rad", se[1]}, {"phi3_rad", se[2]},
                          {"f_px", se[3]}, {"x0_px", se[4]}, {"y0_px", se[5]},
                          {"definition", "sqrt(diag(sigma^2 (J^T J)^-1)), sigma^2 = SSR/(2n-6) of the core residuals"}};
  nlohmann::json corr = nlohmann::json::array();
  for (int a = 0; a < 6; ++a) {
    nlohmann::json row = nlohmann::json::array();
    for (int b = 0; b < 6; ++b) row.push_back(io.correlation(a, b));
    corr.push_back(row);
  }
  j["correlation"] = {{"order", {"phi1", "phi2", "phi3", "f", "x0", "y0"}}, {"matrix", corr}};
  const PrincipalPointCombinations pc = principal_point_combinations(pack_params(al, in), io.covariance);
  j["principal_point"] = {
      {"note",
       "Over a small core field the principal point trades almost exactly against a rotation: x0 against phi2 and "
       "y0 against phi1 (see correlation). x0 and y0 alone are poorly determined; the combinations below, and the "
       "star vectors, are well determined. The polynomial's low-order terms absorb the difference; the radial "
       "baseline (no linear term) is hurt by it."},
      {"corr_x0_phi2", io.correlation(4, 1)},
      {"corr_y0_phi1", io.correlation(5, 0)},
      {"x0_plus_f_phi2_px", {{"value", pc.x_px}, {"standard_error", pc.x_se_px}}},
      {"y0_minus_f_phi1_px", {{"value", pc.y_px}, {"standard_error", pc.y_se_px}}}};
}

}  // namespace

nlohmann::json figures_json(const AxisFigures& f) {
  nlohmann::json j = {{"x_3sigma_arcsec", f.x_3sigma_arcsec}, {"y_3sigma_arcsec", f.y_3sigma_arcsec}, {"points", f.points},
                      {"x_mean_arcsec", f.x_mean_arcsec}, {"y_mean_arcsec", f.y_mean_arcsec},
                      {"x_max_arcsec", f.x_max_arcsec}, {"y_max_arcsec", f.y_max_arcsec}};
  if (!f.has_3sigma()) {
    j["x_3sigma_arcsec"] = nullptr;
    j["y_3sigma_arcsec"] = nullptr;
    j["note"] = kTooFewPoints;
  }
  return j;
}

nlohmann::json method_validation_json(const AxisFigures& f, const std::string& kind, int folds) {
  nlohmann::json v = figures_json(f);
  v["kind"] = kind;
  if (kind == "cross_validation") v["scheme"] = folds > 0 ? std::to_string(folds) + "_fold" : "leave_one_node_out";
  return v;
}

nlohmann::json validation_section_json(const std::string& kind, std::size_t points, std::size_t extrapolated,
                                       const std::string& source) {
  nlohmann::json v = {{"kind", kind}, {"points", points}, {"extrapolated_points", extrapolated}};
  if (kind == "cross_validation") {
    v["note"] =
        "no validation set: each model refitted without the nodes it is evaluated on (alignment kept): one node at a "
        "time (leave_one_node_out), or k folds of interleaved nodes for the iterative fits (methods.*.validation.scheme); "
        "the zone model then synthesises the left-out node from its polynomial, so its figure is close to the "
        "polynomial's and pessimistic: pass a validation set for the zone model's accuracy";
  } else {
    v["source"] = source;
  }
  return v;
}

namespace {

/// What ties the report to its run: versions, command line, time, inputs.
void write_provenance(nlohmann::json& j, const ReportContext& ctx) {
  j["schema_version"] = kReportSchemaVersion;
  j["starcal_version"] = std::string(starcal_version());
  j["generator"] = "starcal fit " + std::string(starcal_version());
  j["command_line"] = ctx.command_line;
  j["created_utc"] = ctx.created_utc.empty() ? utc_now_iso8601() : ctx.created_utc;
  nlohmann::json inputs = nlohmann::json::array();
  for (const auto& f : ctx.inputs) inputs.push_back(to_json(f));
  j["inputs"] = inputs;
  j["input"] = {{"campaign", ctx.campaign_path}, {"validation", ctx.validation_path.empty() ? nlohmann::json(nullptr) : nlohmann::json(ctx.validation_path)}};
}

/// The core pinhole fit (the paper's eq. 6).
void write_core(nlohmann::json& j, const CalibrationFit& fit) {
  const auto& io = fit.interior;
  j["core"] = {{"requested_half_deg", fit.core.requested_half_deg},
               {"used_half_deg", fit.core.used_half_deg},
               {"widened", fit.core.widened},
               {"nodes", fit.core.node_indices.size()},
               {"distinct_azimuths", fit.core.distinct_az},
               {"distinct_elevations", fit.core.distinct_el},
               {"solver", "Eigen LevenbergMarquardt, analytic Jacobian (the paper's eq. 6)"},
               {"lm_status", io.lm_status_text},
               {"iterations", io.iterations},
               {"rms_px", io.rms_px}};
  if (fit.core.widened) {
    j["core"]["note"] = "the requested core held fewer than 3 azimuths x 3 elevations (or 9 nodes); widened to the smallest block that does";
  }
}

/// The campaign: frames, lattice, missing nodes, clipped frames, noise.
void write_campaign(nlohmann::json& j, const Campaign& c) {
  nlohmann::json missing = nlohmann::json::array();
  for (const auto& n : c.nodes) {
    if (!n.present) missing.push_back({{"azimuth_deg", n.azimuth_deg}, {"elevation_deg", n.elevation_deg}, {"frames_in_file", n.frames}});
  }
  nlohmann::json rejected = nlohmann::json::array();
  for (const auto& r : c.rejected) {
    rejected.push_back({{"line", r.line}, {"azimuth_deg", c.azimuths_deg[static_cast<std::size_t>(r.ia)]},
                        {"elevation_deg", c.elevations_deg[static_cast<std::size_t>(r.ie)]}, {"dx_px", r.dx_px}, {"dy_px", r.dy_px}});
  }
  j["campaign"] = {{"frames", c.total_frames},
                   {"lattice", {{"azimuths", c.n_az()}, {"elevations", c.n_el()}, {"azimuths_deg", c.azimuths_deg}, {"elevations_deg", c.elevations_deg}}},
                   {"nodes_present", c.present_count()},
                   {"missing_nodes", missing},
                   {"rejected_frames", c.rejected.size()},
                   {"rejected", rejected},
                   {"clip", {{"rule", "median +- 5 sigma per axis, sigma = 1.4826 * MAD pooled over all nodes"},
                             {"sigma_x_px", c.clip_sigma_x_px}, {"sigma_y_px", c.clip_sigma_y_px}}},
                   {"noise_per_frame_px", {{"x", c.noise_x_px}, {"y", c.noise_y_px}}}};
}

/// The zone mesh: orientation, synthesised nodes, flagged cells.
void write_mesh(nlohmann::json& j, const CalibrationFit& fit) {
  const auto& mb = fit.mesh_build;
  nlohmann::json synth = nlohmann::json::array();
  for (int li : mb.synthesized_nodes) synth.push_back(node_ref(fit.field, li));
  nlohmann::json flagged = nlohmann::json::array();
  const auto& m = fit.model.mesh;
  for (int jj = 0; jj + 1 < m.ny; ++jj) {
    for (int ii = 0; ii + 1 < m.nx; ++ii) {
      const auto f = m.cell_flags[static_cast<std::size_t>(jj * (m.nx - 1) + ii)];
      if (f != 0) flagged.push_back({{"i", ii}, {"j", jj}, {"synthesized_corner", (f & kCellSynthesizedCorner) != 0}, {"disabled", (f & kCellDisabled) != 0}});
    }
  }
  j["mesh"] = {{"nx", m.nx}, {"ny", m.ny}, {"cells", (m.nx - 1) * (m.ny - 1)},
               {"orientation", {{"transpose", mb.orientation.transpose}, {"flip_i", mb.orientation.flip_i}, {"flip_j", mb.orientation.flip_j},
                                {"note", "from the data: i grows with x_px, j with y_px"}}},
               {"synthesized_nodes", synth},
               {"synthesized_node_rule", "a missing node is placed where the polynomial-corrected residual is zero (x + poly(x) = ideal point)"},
               {"flagged_cells", flagged}};
}

/// Every method's figures, and the validation section.
void write_methods(nlohmann::json& j, const CalibrationFit& fit, const ReportContext& ctx) {
  nlohmann::json methods = nlohmann::json::object();
  for (const auto& mr : fit.methods) {
    methods[mr.name] = {{"description", mr.description},
                        {"train", figures_json(mr.train)},
                        {"validation", method_validation_json(mr.validation, fit.validation_kind, mr.cross_validation_folds)}};
  }
  j["methods"] = methods;
  j["validation"] = validation_section_json(fit.validation_kind, fit.validation_points.size(), fit.validation_extrapolated,
                                            ctx.validation_path);
}

/// The boundary jump (the paper's §2.1) and the attitude estimate (§1.3).
void write_jump_and_attitude(nlohmann::json& j, const CalibrationFit& fit) {
  j["boundary_jump_3sigma_arcsec"] = fit.jump.three_sigma_arcsec;
  j["boundary_jump"] = {{"definition", "3 * RMS (sigma about zero) of the angle between the star vectors computed with "
                                       "either neighbouring cell, at points strictly inside every interior edge"},
                        {"edges", fit.jump.edges}, {"samples", fit.jump.samples.size()},
                        {"rms_arcsec", fit.jump.rms_arcsec}, {"max_arcsec", fit.jump.max_arcsec},
                        {"paper_3sigma_arcsec", 0.144}};
  j["attitude_estimate"] = {{"stars", fit.stars}, {"x_3sigma_arcsec", fit.attitude_x_3sigma_arcsec},
                            {"y_3sigma_arcsec", fit.attitude_y_3sigma_arcsec},
                            {"method", fit.table_method}, {"from", fit.validation_kind},
                            {"definition", "single-star 3 sigma / sqrt(stars) (the paper's section 1.3)"}};
  if (const MethodResult* z = fit.method(fit.table_method); z != nullptr && !z->validation.has_3sigma()) {
    j["attitude_estimate"]["x_3sigma_arcsec"] = nullptr;
    j["attitude_estimate"]["y_3sigma_arcsec"] = nullptr;
    j["attitude_estimate"]["note"] = kTooFewPoints;
  }
}

/// The table written, the plot folder and the OpenCV camera.
void write_outputs(nlohmann::json& j, const CalibrationFit& fit, const ReportContext& ctx) {
  if (!ctx.table_data.empty()) {
    j["table"] = table_facts_json(ctx.table_path, ctx.table_data);
  } else {
    j["table"] = {{"path", ctx.table_path}, {"scalar", ctx.scalar}, {"bytes", ctx.table_bytes}};
  }
  j["plots_dir"] = ctx.plots_dir;
  if (auto cv = opencv_camera_report(fit, ctx.opencv_path); !cv.is_null()) j["opencv_camera"] = std::move(cv);
}

}  // namespace

nlohmann::json fit_report_json(const CalibrationFit& fit, const ReportContext& ctx) {
  nlohmann::json j;
  write_provenance(j, ctx);
  j["detector"] = {{"width_px", fit.model.detector_width_px}, {"height_px", fit.model.detector_height_px}};
  write_geometry(j, fit.interior.intrinsics, fit.interior.alignment, fit.interior);
  write_core(j, fit);
  write_campaign(j, fit.campaign);
  write_mesh(j, fit);
  write_methods(j, fit, ctx);
  write_jump_and_attitude(j, fit);
  write_outputs(j, fit, ctx);
  return j;
}

void add_table_geometry(nlohmann::json& j, const TableGeometry& t) {
  j["table"]["method"] = t.method;
  if (t.model == nullptr || t.core == nullptr) return;
  const nlohmann::json before = j;
  write_geometry(j, t.model->intrinsics, t.model->alignment, *t.core);
  nlohmann::json pre = {{"intrinsics", before["intrinsics"]},
                        {"alignment_rad", before["alignment_rad"]},
                        {"principal_point",
                         {{"x0_plus_f_phi2_px", before["principal_point"]["x0_plus_f_phi2_px"]["value"]},
                          {"y0_minus_f_phi1_px", before["principal_point"]["y0_minus_f_phi1_px"]["value"]}}},
                        {"core_rms_px", before["core"]["rms_px"]},
                        {"note", t.pre_correction_note}};
  j["pre_correction_fit"] = pre;
}

std::string table_geometry_text(const TableGeometry& t) {
  if (t.model == nullptr || t.core == nullptr) return "";
  const Intrinsics& in = t.model->intrinsics;
  const Alignment& al = t.model->alignment;
  const PrincipalPointCombinations pc = principal_point_combinations(pack_params(al, in), t.core->covariance);
  char b[320];
  std::snprintf(b, sizeof b,
                "table (%s): f = %.3f px, x0 = %.3f px, y0 = %.3f px; phi = (%.6f, %.6f, %.6f) rad; x0+f*phi2 = %.3f, "
                "y0-f*phi1 = %.3f px (the report's intrinsics, alignment_rad)\n",
                t.method.c_str(), in.f_px, in.x0_px, in.y0_px, al.phi1, al.phi2, al.phi3, pc.x_px, pc.y_px);
  return b;
}

std::string fit_summary_text(const CalibrationFit& fit) {
  const auto& io = fit.interior;
  const auto& c = fit.campaign;
  char b[512];
  std::string o;
  std::snprintf(b, sizeof b, "campaign %s: %zu frames, %d x %d lattice, %zu nodes, %zu rejected frames, noise %.4f/%.4f px\n",
                c.source.c_str(), c.total_frames, c.n_az(), c.n_el(), c.present_count(), c.rejected.size(), c.noise_x_px, c.noise_y_px);
  o += b;
  std::snprintf(b, sizeof b, "core |az|,|el| <= %.3g deg%s: %zu nodes, LM %s in %d iterations, rms %.4f px\n",
                fit.core.used_half_deg, fit.core.widened ? " (widened)" : "", fit.core.node_indices.size(),
                io.lm_status_text.c_str(), io.iterations, io.rms_px);
  o += b;
  std::snprintf(b, sizeof b, "f = %.3f px, x0 = %.3f +- %.2f px, y0 = %.3f +- %.2f px; phi = (%.6f, %.6f, %.6f) rad\n",
                io.intrinsics.f_px, io.intrinsics.x0_px, io.standard_error[4], io.intrinsics.y0_px, io.standard_error[5],
                io.alignment.phi1, io.alignment.phi2, io.alignment.phi3);
  o += b;
  std::snprintf(b, sizeof b, "  (x0 trades against phi2, y0 against phi1: corr %.3f, %.3f; x0+f*phi2 = %.3f +- %.3f, y0-f*phi1 = %.3f +- %.3f px)\n",
                io.correlation(4, 1), io.correlation(5, 0), io.x0_plus_f_phi2, io.x0_plus_f_phi2_se, io.y0_minus_f_phi1, io.y0_minus_f_phi1_se);
  o += b;
  if (!fit.mesh_build.synthesized_nodes.empty()) {
    o += "missing nodes synthesised from the model:";
    for (int li : fit.mesh_build.synthesized_nodes) {
      const auto& n = fit.field.nodes[static_cast<std::size_t>(li)];
      std::snprintf(b, sizeof b, " (%g, %g)", n.azimuth_deg, n.elevation_deg);
      o += b;
    }
    o += "\n";
  }
  std::snprintf(b, sizeof b, "%-12s %-34s %-34s (3 sigma and max |error|, arcsec, x/y; validation = %s)\n", "method", "train",
                "validation", fit.validation_kind.c_str());
  o += b;
  const bool cv = fit.validation_kind == "cross_validation";
  for (const auto& m : fit.methods) {
    const std::string scheme = !cv ? "" : m.cross_validation_folds > 0 ? "  " + std::to_string(m.cross_validation_folds) + "-fold" : "  leave-one-out";
    std::snprintf(b, sizeof b, "%-12s %-34s %s%s\n", m.name.c_str(), figures_with_max_text(m.train).c_str(),
                  figures_with_max_text(m.validation).c_str(), scheme.c_str());
    o += b;
  }
  if (cv) {
    o += "  no validation set: the validation column is cross-validation (leave-one-out unless marked k-fold);\n"
         "  it is pessimistic for zone division (a left-out node is rebuilt from the polynomial), so it ranks zone\n"
         "  below what a validation set shows: pass --validation for the zone model's accuracy\n";
  }
  // The attitude estimate of the table that was written (its method).
  const MethodResult* zone = fit.method(fit.table_method);
  const AxisFigures zone_validation = zone != nullptr ? zone->validation : AxisFigures{kMinPointsFor3Sigma};
  const std::string of_table = fit.table_method == "zone" ? "" : ", " + fit.table_method + " (the table)";
  std::snprintf(b, sizeof b, "boundary jump 3 sigma %.4f arcsec (max %.4f); attitude estimate (N = %d%s) %s arcsec%s\n",
                fit.jump.three_sigma_arcsec, fit.jump.max_arcsec, fit.stars, of_table.c_str(),
                pair_text(zone_validation, fit.attitude_x_3sigma_arcsec, fit.attitude_y_3sigma_arcsec, "%.2f").c_str(),
                zone_validation.has_3sigma() ? "" : " (fewer than 10 validation points)");
  o += b;
  if (!fit.methods.empty() && !fit.methods.front().validation.has_3sigma()) {
    o += "validation: fewer than 10 points, so no 3 sigma figure\n";
  }
  return o;
}

}  // namespace starcal::ground
