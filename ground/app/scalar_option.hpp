// `--scalar f64|f32|fixed`: the runtime scalar, named the same way by every
// command that takes it (fit, apply, sky). parse_scalar_kind() of ground/table
// is the one parser; a name it does not know is refused while the command
// line is read, before anything runs.
#pragma once

#include <CLI/CLI.hpp>

#include <string>

#include "command.hpp"
#include "starcal/common/table_layout.hpp"
#include "starcal/ground/table/table_report.hpp"

namespace starcal::app {

/// Adds the --scalar option to `sub`, stored in `value`.
inline CLI::Option* add_scalar_option(CLI::App* sub, std::string& value, const std::string& help) {
  CLI::Option* option = sub->add_option("--scalar", value, help);
  option->check(CLI::Validator(
      [](std::string& name) -> std::string {
        if (starcal::ground::parse_scalar_kind(name)) return {};
        return "must be f64, f32 or fixed, not '" + name + "'";
      },
      "f64|f32|fixed", "scalar kind"));
  return option;
}

/// The scalar kind a --scalar value names.
inline starcal::common::ScalarKind scalar_kind(const std::string& value) {
  const auto kind = starcal::ground::parse_scalar_kind(value);
  if (!kind) throw CommandError("--scalar must be f64, f32 or fixed, not '" + value + "'");
  return *kind;
}

}  // namespace starcal::app
