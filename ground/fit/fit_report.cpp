#include "starcal/ground/fit/fit_report.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "starcal/ground/core/geometry.hpp"
#include "starcal/ground/io/svg_plot.hpp"
#include "starcal/ground/models/opencv_camera.hpp"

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

/// A 3σ pair with its max beside it: "0.52 / 0.61 (max 0.90 / 1.02)", or "n/a".
std::string figures_with_max_text(const AxisFigures& f) {
  if (!f.has_3sigma()) return "n/a";
  char b[128];
  std::snprintf(b, sizeof b, "%.2f / %.2f (max %.2f / %.2f)", f.x_3sigma_arcsec, f.y_3sigma_arcsec, f.x_max_arcsec,
                f.y_max_arcsec);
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
  if (const auto* cv = dynamic_cast<const OpenCvDistortion*>(fit.fitted("opencv14"))) {
    const OpenCvCamera& cam = cv->camera();
    j["opencv_camera"] = {{"path", ctx.opencv_path.empty() ? nlohmann::json(nullptr) : nlohmann::json(ctx.opencv_path)},
                          {"coefficients", cam.coefficients},
                          {"fx_px", cam.fx}, {"fy_px", cam.fy}, {"cx_px", cam.cx}, {"cy_px", cam.cy},
                          {"distortion", cam.dist},
                          {"train_rms_px", cam.train_rms_px},
                          {"lm_iterations", cam.lm_iterations},
                          {"max_abs_coefficient", opencv_max_abs_coefficient(cam)},
                          {"degenerate", opencv_max_abs_coefficient(cam) > kOpenCvDegenerateCoefficient}};
  }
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

namespace {

std::string csv_num(double v) {
  char b[40];
  std::snprintf(b, sizeof b, "%.9g", v);
  return b;
}

void mesh_lines(SvgPlot& p, const ZoneMesh& m) {
  for (int j = 0; j < m.ny; ++j) {
    for (int i = 0; i < m.nx; ++i) {
      const std::size_t k = static_cast<std::size_t>(j * m.nx + i);
      if (i + 1 < m.nx) p.line(m.node_x[k], m.node_y[k], m.node_x[k + 1], m.node_y[k + 1], "#ddd");
      if (j + 1 < m.ny) p.line(m.node_x[k], m.node_y[k], m.node_x[k + static_cast<std::size_t>(m.nx)], m.node_y[k + static_cast<std::size_t>(m.nx)], "#ddd");
    }
  }
}

// The residual field Δ = ideal − actual at the nodes, before any correction:
// what every model is fitted to.
void distortion_plot(const CalibrationFit& fit, std::map<std::string, std::string>& out) {
  const double w = fit.model.detector_width_px, h = fit.model.detector_height_px;
  double dmax = 0.0;
  for (const auto& n : fit.field.nodes) {
    if (n.present) dmax = std::max(dmax, std::hypot(n.dx_px, n.dy_px));
  }
  // Longest arrow about one cell across.
  const double cell = w / std::max(2, fit.campaign.n_az());
  // The largest 1-2-5 step that keeps the longest arrow within a cell.
  double scale = 1.0;
  if (dmax > 0.0) {
    const double want = cell / dmax, decade = std::pow(10.0, std::floor(std::log10(want)));
    scale = want >= 5 * decade ? 5 * decade : want >= 2 * decade ? 2 * decade : decade;
  }
  SvgPlot p(760, 800, "distortion before correction: residual of the pinhole fit at the nodes");
  char b[200];
  std::snprintf(b, sizeof b, "arrows = ideal - measured centroid (the correction to add), px x %.0f; largest %.3f px", scale, dmax);
  p.note(b);
  p.set_axes(-0.5, w - 0.5, -0.5, h - 0.5, "x (px)", "y (px, down)", true);
  mesh_lines(p, fit.model.mesh);
  std::string csv = "azimuth_deg,elevation_deg,x_px,y_px,dx_px,dy_px\n";
  for (const auto& n : fit.field.nodes) {
    if (!n.present) continue;
    p.dot(n.x_px, n.y_px, 1.5, "#888");
    p.arrow(n.x_px, n.y_px, n.dx_px * scale, n.dy_px * scale, "#bf5f1f");
    csv += csv_num(n.azimuth_deg) + "," + csv_num(n.elevation_deg) + "," + csv_num(n.x_px) + "," + csv_num(n.y_px) + "," +
           csv_num(n.dx_px) + "," + csv_num(n.dy_px) + "\n";
  }
  p.legend("node residual (x" + csv_num(scale) + ")", "#bf5f1f");
  p.legend("node mesh", "#ddd");
  p.legend("node (measured centroid)", "#888");
  out["distortion.svg"] = p.str();
  out["distortion.csv"] = csv;
}

}  // namespace

std::map<std::string, std::string> fit_plots(const CalibrationFit& fit) {
  std::map<std::string, std::string> out;
  const auto& in = fit.interior.intrinsics;
  const double w = fit.model.detector_width_px, h = fit.model.detector_height_px;
  distortion_plot(fit, out);
  for (const auto& mr : fit.methods) {
    const DistortionModel* model = fit.fitted(mr.name);
    if (model == nullptr) continue;
    SvgPlot p(760, 800, "residual error after the " + mr.name + " correction (" + fit.validation_kind + ")");
    const double scale = 1000.0;
    char b[200];
    std::snprintf(b, sizeof b, "3 sigma x/y: train %s\", validation %s\"; arrows = error in px x %.0f",
                  figures_with_max_text(mr.train).c_str(), figures_with_max_text(mr.validation).c_str(), scale);
    p.note(b);
    p.set_axes(-0.5, w - 0.5, -0.5, h - 0.5, "x (px)", "y (px, down)", true);
    // Mesh lines for orientation.
    const auto& m = fit.model.mesh;
    mesh_lines(p, m);
    for (std::size_t k = 0; k < m.node_x.size(); ++k) {
      p.dot(m.node_x[k], m.node_y[k], m.node_synthesized[k] ? 3.5 : 1.5, m.node_synthesized[k] ? "#d00" : "#888");
    }
    // The error in pixels: the angle errors times f (ΔLy moves along x, ΔLx along y).
    const auto& pts = fit.validation_points;
    std::string csv = "azimuth_deg,elevation_deg,x_px,y_px,error_x_arcsec,error_y_arcsec,error_x_px,error_y_px\n";
    for (std::size_t k = 0; k < pts.size() && k < mr.validation_errors.size(); ++k) {
      const Eigen::Vector2d e = mr.validation_errors[k] * in.f_px;
      p.arrow(pts[k].x_px, pts[k].y_px, -e.y() * scale, -e.x() * scale, "#1f5fbf");
      csv += csv_num(pts[k].azimuth_deg) + "," + csv_num(pts[k].elevation_deg) + "," + csv_num(pts[k].x_px) + "," +
             csv_num(pts[k].y_px) + "," + csv_num(mr.validation_errors[k].x() * kArcsecPerRad) + "," +
             csv_num(mr.validation_errors[k].y() * kArcsecPerRad) + "," + csv_num(-e.y()) + "," + csv_num(-e.x()) + "\n";
    }
    p.line(20, h - 30, 20 + 0.05 * scale, h - 30, "#000", 2.0);
    p.text(20, h - 40, "0.05 px", 10);
    p.legend(fit.validation_kind == "validation_set" ? "validation point error (x1000)" : "cross-validated node error (x1000)", "#1f5fbf");
    p.legend("node mesh", "#ddd");
    p.legend("node", "#888");
    p.legend("synthesised node", "#d00");
    out[mr.name + "-residuals.svg"] = p.str();
    out[mr.name + "-residuals.csv"] = csv;
  }
  {
    const auto& s = fit.jump.samples;
    double ymax = 0.0;
    for (const auto& q : s) ymax = std::max(ymax, q.jump_arcsec);
    SvgPlot p(900, 420, "boundary jump along interior cell edges (cf. the paper's Fig. 4)");
    char b[200];
    std::snprintf(b, sizeof b, "3 x RMS = %.4f arcsec (paper: 0.144), max %.4f arcsec, %zu edges", fit.jump.three_sigma_arcsec,
                  fit.jump.max_arcsec, fit.jump.edges);
    p.note(b);
    p.set_axes(0, static_cast<double>(std::max<std::size_t>(s.size(), 1)), 0, ymax > 0 ? ymax * 1.1 : 1.0,
               "edge sample (edges in order: vertical, then horizontal)", "jump (arcsec)");
    std::vector<std::pair<double, double>> line;
    for (std::size_t k = 0; k < s.size(); ++k) line.emplace_back(static_cast<double>(k), s[k].jump_arcsec);
    p.polyline(line, "#bf1f1f", 0.8);
    p.line(0, fit.jump.three_sigma_arcsec, static_cast<double>(s.size()), fit.jump.three_sigma_arcsec, "#1f5fbf", 1.0);
    p.legend("jump at sample", "#bf1f1f");
    p.legend("3 x RMS", "#1f5fbf");
    out["boundary-jump.svg"] = p.str();
    std::string csv = "sample,edge,x_px,y_px,jump_arcsec\n";
    for (std::size_t k = 0; k < s.size(); ++k) {
      csv += std::to_string(k) + "," + std::to_string(s[k].edge) + "," + csv_num(s[k].x_px) + "," + csv_num(s[k].y_px) + "," +
             csv_num(s[k].jump_arcsec) + "\n";
    }
    out["boundary-jump.csv"] = csv;
  }
  return out;
}

}  // namespace starcal::ground
