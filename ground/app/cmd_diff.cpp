// starcal diff A.bin B.bin [--report R.json] [--plots DIR] [--grid N] [--temperature T]
// Two tables' star vectors over the field, the common rotation removed: see
// starcal/ground/fit/table_diff.hpp.
#include <iostream>
#include <memory>
#include <string>

#include "command.hpp"
#include "starcal/ground/fit/table_diff.hpp"

void starcal::app::add_diff_command(CLI::App& app) {
  auto o = std::make_shared<starcal::ground::DiffOptions>();
  auto a = std::make_shared<std::string>();
  auto b = std::make_shared<std::string>();
  auto report = std::make_shared<std::string>();
  auto* sub = app.add_subcommand("diff", "Difference of two tables' star vectors over the field, common rotation removed");
  sub->add_option("a", *a, "the reference table")->required();
  sub->add_option("b", *b, "the table compared with it (same detector)")->required();
  sub->add_option("--report", *report, "output report JSON");
  auto plots = std::make_shared<std::string>();
  sub->add_option("--plots", *plots, "plot folder: diff.svg and diff.csv (the difference at every grid centroid)");
  sub->add_option("--grid", o->grid, "centroids per detector side (grid x grid over the detector)")
      ->check(starcal::app::integer_in(2, 4096))
      ->capture_default_str();
  auto* temp = sub->add_option("--temperature", o->temperature_c,
                               "degC at which tables with a temperature model are compared (default: each table's "
                               "reference temperature)")
                   ->check(starcal::app::finite_in(-273.15, 1000.0));
  sub->callback([=] {
    o->a = *a;
    o->b = *b;
    o->report = *report;
    o->plots = *plots;
    o->has_temperature = temp->count() > 0;
    o->command_line = starcal::app::invocation();
    const auto r = starcal::ground::run_diff_command(*o);
    std::cout << r.summary;
    if (!report->empty()) std::cout << "wrote " << *report << "\n";
  });
}
