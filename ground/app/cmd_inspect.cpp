// starcal inspect T.bin [--json]: prints every header field, the mesh, a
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
#include "starcal/ground/table/report_trace.hpp"
#include "starcal/ground/table/table_report.hpp"

void starcal::app::add_inspect_command(CLI::App& app) {
  auto* sub = app.add_subcommand("inspect", "Print and verify a packed coefficient table");
  auto path = std::make_shared<std::string>();
  auto json = std::make_shared<bool>(false);
  sub->add_option("table", *path, "packed coefficient table")->required();
  sub->add_flag("--json", *json,
                "print JSON: path, bytes, scalar, crc32 (as a fit report's table entry), header fields, per-runtime "
                "load status, verdict, the temperature model (thermal, null without one), and the text description "
                "line by line");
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
  });
}
