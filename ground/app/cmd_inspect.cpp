// starcal inspect T.bin [--json]: prints every header field, the mesh, a
// coefficient summary, and verifies the table with the flight decoder (in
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
                "load status, verdict, and the text description line by line");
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
