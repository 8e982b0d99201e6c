// starcal inspect T.bin [--json] [--report R.json]: prints every header field, the mesh, a
// coefficient summary, the optional blocks (S-curve, temperature model), and
// verifies the table with the flight decoder (in
// each runtime scalar). --json prints the same as JSON, with the table facts
// a fit report records (path, bytes, scalar, crc32). Exit status 1 with the
// status name when the table is bad.
#include <iostream>
#include <memory>
#include <stdexcept>
#include <string>

#include "command.hpp"
#include "starcal/ground/io/input_file.hpp"
#include "starcal/ground/table/report_trace.hpp"
#include "starcal/ground/table/table_report.hpp"

namespace {

/// --report R.json: the fit report records its table's size and stored
/// CRC-32 (table.bytes, table.crc32); a report beside another run's table
/// (a set mixed by a kill -9 between the renames, or files copied from two
/// runs) is told apart by them. Throws "R.json: reason" on a mismatch or a
/// report without them.
void check_report_against_table(const std::string& report_path, const std::string& table_path,
                                const nlohmann::json& facts) {
  const std::string text = starcal::ground::read_input_file(
      report_path, {std::size_t{1} << 30, 0, "report", "a fit report is far smaller"});
  nlohmann::json rep;
  try {
    rep = nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {
    throw std::runtime_error(report_path + ": not a JSON report: " + e.what());
  }
  const auto* t = rep.is_object() && rep.contains("table") ? &rep["table"] : nullptr;
  if (t == nullptr || !t->is_object() || !t->contains("crc32") || !t->contains("bytes") || !(*t)["crc32"].is_string() ||
      !(*t)["bytes"].is_number_unsigned()) {
    throw std::runtime_error(report_path + ": the report records no table.crc32 and table.bytes (not a fit report)");
  }
  const std::string want_crc = (*t)["crc32"].get<std::string>();
  const auto want_bytes = (*t)["bytes"].get<std::uint64_t>();
  const std::string have_crc = facts.value("crc32", std::string());
  const auto have_bytes = facts.value("bytes", std::uint64_t{0});
  if (want_crc != have_crc || want_bytes != have_bytes) {
    throw std::runtime_error(report_path + ": this report is not of " + table_path + ": it records a table of " +
                             std::to_string(want_bytes) + " bytes with CRC-32 " + want_crc + ", the table has " +
                             std::to_string(have_bytes) + " bytes with CRC-32 " +
                             (have_crc.empty() ? std::string("(none)") : have_crc) +
                             " (a mixed output set: another run's report or table, or a run stopped between "
                             "its renames)");
  }
}

}  // namespace

void starcal::app::add_inspect_command(CLI::App& app) {
  auto* sub = app.add_subcommand("inspect", "Print and verify a packed coefficient table");
  auto path = std::make_shared<std::string>();
  auto json = std::make_shared<bool>(false);
  sub->add_option("table", *path, "packed coefficient table")->required();
  sub->add_flag("--json", *json,
                "print JSON: path, bytes, scalar, crc32 (as a fit report's table entry), header fields, per-runtime "
                "load status, verdict, the temperature model (thermal, null without one), and the text description "
                "line by line");
  auto report = std::make_shared<std::string>();
  sub->add_option("--report", *report,
                  "also check that this fit report is the table's (same table.bytes and table.crc32): exit 1 when "
                  "the two come from different runs");
  sub->callback([=] {
    const auto bytes = starcal::ground::read_table_file(*path);
    const auto check = starcal::ground::check_table(bytes);
    const std::string text = starcal::ground::describe_table(bytes, check);
    if (*json) {
      nlohmann::json j = starcal::ground::table_facts_json(*path, bytes);
      nlohmann::json lines = nlohmann::json::array();
      for (std::size_t pos = 0; pos < text.size();) {
        std::size_t nl = text.find('\n', pos);
        if (nl == std::string::npos) nl = text.size();
        lines.push_back(text.substr(pos, nl - pos));
        pos = nl + 1;
      }
      j["description"] = lines;
      // The temperature model, when the table has one (null otherwise).
      const auto thermal = starcal::ground::read_thermal_block(bytes);
      if (thermal) {
        nlohmann::json t;
        t["order"] = thermal->order;
        t["reference_c"] = thermal->reference_c;
        t["lo_c"] = thermal->lo_c;
        t["hi_c"] = thermal->hi_c;
        t["margin_c"] = starcal::common::kThermalMarginC;
        const char* names[3] = {"f", "x0", "y0"};
        for (std::size_t k = 0; k < starcal::common::kThermalParams; ++k) {
          const std::string name = k < 3u ? names[k]
                                   : (k < starcal::common::thp::kRy ? "rx" + std::to_string(k - starcal::common::thp::kRx)
                                                                     : "ry" + std::to_string(k - starcal::common::thp::kRy));
          t["d1_per_c"][name] = thermal->d1[k];
          t["d2_per_c2"][name] = thermal->d2[k];
        }
        j["thermal"] = t;
      } else {
        j["thermal"] = nullptr;
      }
      // The recalibration block, when the table has one (null otherwise).
      const auto recal = starcal::ground::read_recalibration_block(bytes);
      if (recal) {
        j["recalibration"] = {
            {"start", recal->from_table ? "table" : "nominal_pinhole"},
            {"base_table_crc32", recal->from_table ? nlohmann::json(starcal::ground::crc32_hex(recal->base_crc32))
                                                   : nlohmann::json(nullptr)},
            {"base_table_bytes", recal->from_table ? nlohmann::json(recal->base_bytes) : nlohmann::json(nullptr)},
            {"change", {{"f_px", recal->df_px}, {"x0_px", recal->dx0_px}, {"y0_px", recal->dy0_px}, {"radial_px", recal->radial_px}}}};
      } else {
        j["recalibration"] = nullptr;
      }
      std::cout << j.dump(2) << "\n";
    } else {
      std::cout << "table                " << *path << "\n" << text;
    }
    std::cout.flush();
    if (check.status != starcal::common::TableStatus::kOk) {
      throw std::runtime_error(*path + ": bad table: " + starcal::common::table_status_name(check.status));
    }
    if (!report->empty()) {
      check_report_against_table(*report, *path, starcal::ground::table_facts_json(*path, bytes));
      if (!*json) std::cout << "report               " << *report << ": of this table (bytes and CRC-32 agree)\n";
    }
  });
}
