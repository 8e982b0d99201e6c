#include "starcal/ground/fit/fit_command.hpp"

#include <stdexcept>
#include <system_error>

#include "starcal/ground/io/atomic_file.hpp"
#include "starcal/ground/fit/fit_report.hpp"
#include "starcal/ground/fit/scurve_report.hpp"
#include "starcal/ground/table/table_writer.hpp"

namespace starcal::ground {

std::filesystem::path default_plots_dir(const std::filesystem::path& report) {
  std::filesystem::path p = report;
  if (p.extension() == ".json") p.replace_extension();
  p += "-plots";
  return p;
}

namespace {

common::ScalarKind scalar_kind(const std::string& s) {
  if (s == "f64") return common::ScalarKind::kF64;
  if (s == "f32") return common::ScalarKind::kF32;
  if (s == "fixed") return common::ScalarKind::kFixed;
  throw std::invalid_argument("--scalar must be f64, f32 or fixed, not '" + s + "'");
}

}  // namespace

FitCommandResult run_fit_command(const FitCommandOptions& o) {
  if (o.table.empty() || o.report.empty()) throw std::invalid_argument("fit: --table and --report are required");
  const common::ScalarKind kind = scalar_kind(o.scalar);
  FitCommandResult r;
  const Campaign campaign = read_campaign_csv(o.campaign, o.campaign_options);
  std::vector<TurntablePoint> validation;
  if (!o.validation.empty()) validation = read_validation_csv(o.validation, o.campaign_options.angle_tolerance_deg);
  r.fit = fit_calibration(campaign, o.validation.empty() ? nullptr : &validation, o.fit);
  if (!o.scurve_scan.empty()) {
    const Scan scan = read_scan_csv(o.scurve_scan, o.campaign_options);
    r.scurve = compensate_scurve(campaign, scan, o.validation.empty() ? nullptr : &validation, o.fit);
    r.fit.methods.push_back(r.scurve->zone_scurve);
  }
  std::vector<std::uint8_t> table;
  try {
    table = pack_table(r.scurve ? r.scurve->corrected.model : r.fit.model, kind);
  } catch (const std::exception& e) {
    throw std::runtime_error(o.campaign.string() + ":0: the fitted model cannot be packed as " + o.scalar + ": " + e.what());
  }
  const std::filesystem::path plots_dir = o.plots.empty() ? default_plots_dir(o.report) : o.plots;
  ReportContext ctx;
  ctx.campaign_path = o.campaign.string();
  ctx.validation_path = o.validation.string();
  ctx.table_path = o.table.string();
  ctx.scalar = o.scalar;
  ctx.table_bytes = table.size();
  ctx.plots_dir = plots_dir.string();
  r.report = fit_report_json(r.fit, ctx);
  if (r.scurve) add_scurve_report(r.report, *r.scurve, o.scurve_scan.string());
  const std::string report_text = r.report.dump(2) + "\n";
  const auto plots = fit_plots(r.fit);
  r.summary = fit_summary_text(r.fit);
  if (r.scurve) r.summary += scurve_summary_text(*r.scurve);
  // Before writing anything: every output must have a folder to go into, so
  // that a bad report path cannot leave a new table (or destroy an old one).
  for (const auto& out : {o.table, o.report}) {
    const std::filesystem::path parent = out.has_parent_path() ? out.parent_path() : std::filesystem::path(".");
    std::error_code ec;
    if (!std::filesystem::is_directory(parent, ec)) {
      throw std::runtime_error(out.string() + ": cannot write: " + parent.string() + " is not a folder");
    }
  }
  {
    std::error_code ec;
    const std::filesystem::path pp = plots_dir.has_parent_path() ? plots_dir.parent_path() : std::filesystem::path(".");
    if (std::filesystem::exists(plots_dir, ec) ? !std::filesystem::is_directory(plots_dir, ec)
                                               : !std::filesystem::is_directory(pp, ec)) {
      throw std::runtime_error(plots_dir.string() + ": cannot create the plot folder (report " + o.report.string() + ")");
    }
  }
  // Stage every output completely beside its target, then rename them all:
  // a failure before the renames (full disk, a folder in the way) leaves
  // every earlier file exactly as it was.
  bool created_dir = false;
  try {
    StagedOutputs out;
    out.stage(o.table, std::span<const std::uint8_t>(table));
    std::error_code ec;
    if (!std::filesystem::exists(plots_dir)) {
      created_dir = std::filesystem::create_directories(plots_dir, ec);
      if (ec) throw std::runtime_error(plots_dir.string() + ": cannot create the plot folder: " + ec.message());
    }
    for (const auto& [name, svg] : plots) out.stage(plots_dir / name, svg);
    out.stage(o.report, report_text);
    r.written = out.commit();
  } catch (...) {
    std::error_code ec;
    if (created_dir) std::filesystem::remove_all(plots_dir, ec);
    throw;
  }
  return r;
}

}  // namespace starcal::ground
