// starcal inspect T.bin: prints every header field, the mesh, a coefficient
// summary, and verifies the table with the flight decoder (in each runtime
// scalar). Exit status 1 with the status name when the table is bad.
#include <iostream>
#include <memory>
#include <stdexcept>
#include <string>

#include "command.hpp"
#include "starcal/ground/table/table_report.hpp"

namespace {

static starcal::app::Registration reg{[](CLI::App& app) {
  auto* sub = app.add_subcommand("inspect", "Print and verify a packed coefficient table");
  auto path = std::make_shared<std::string>();
  sub->add_option("table", *path, "packed coefficient table")->required();
  sub->callback([=] {
    const auto bytes = starcal::ground::read_table_file(*path);
    const auto check = starcal::ground::check_table(bytes);
    std::cout << "table                " << *path << "\n" << starcal::ground::describe_table(bytes, check);
    std::cout.flush();
    if (check.status != starcal::common::TableStatus::kOk) {
      throw std::runtime_error(*path + ":0: bad table: " + starcal::common::table_status_name(check.status));
    }
  });
}};

}  // namespace
