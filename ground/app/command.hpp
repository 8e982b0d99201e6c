// The subcommands of `starcal`. Each cmd_<name>.cpp defines one
// add_<name>_command(); commands.cpp lists them all, in one place.
#pragma once

#include <CLI/CLI.hpp>

#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <functional>
#include <stdexcept>
#include <string>
#include <system_error>
#include <vector>

namespace starcal::app {

/// Adds its subcommand (options and callback) to the application.
void add_apply_command(CLI::App& app);
void add_demo_command(CLI::App& app);
void add_diff_command(CLI::App& app);
void add_evaluate_command(CLI::App& app);
void add_export_c_command(CLI::App& app);
void add_fit_command(CLI::App& app);
void add_inspect_command(CLI::App& app);
void add_recalibrate_command(CLI::App& app);
void add_simulate_command(CLI::App& app);
void add_sky_command(CLI::App& app);

/// Adds every subcommand, in the order `starcal --help` lists them.
void add_commands(CLI::App& app);

/// The command line as given to main() (recorded in reports).
inline std::vector<std::string>& invocation() {
  static std::vector<std::string> args;
  return args;
}

/// Thrown by a command's callback to end with a message and a nonzero exit
/// status; main() prints "starcal: <what>" to stderr.
struct CommandError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// Strict checks of numeric options, applied to the text before CLI11
/// converts it: the whole text must be one number (std::from_chars), so
/// "+-9", "0x10", "1e3" for an integer, "-1" for an unsigned value (which a
/// plain conversion wraps to 2^64 - 1), "inf" and "nan" are all refused.
inline CLI::Validator integer_in(long long lo, long long hi) {
  const std::string range = "[" + std::to_string(lo) + ", " + std::to_string(hi) + "]";
  return CLI::Validator(
      [lo, hi, range](std::string& text) -> std::string {
        long long v = 0;
        const char* end = text.data() + text.size();
        const auto r = std::from_chars(text.data(), end, v);
        if (r.ec != std::errc{} || r.ptr != end || v < lo || v > hi) {
          return "must be a whole number in " + range + ", not '" + text.substr(0, 40) + "'";
        }
        return {};
      },
      "INT in " + range);
}

inline CLI::Validator unsigned_integer() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        std::uint64_t v = 0;
        const char* end = text.data() + text.size();
        const auto r = std::from_chars(text.data(), end, v);
        if (r.ec != std::errc{} || r.ptr != end) {
          return "must be a whole number in [0, 18446744073709551615] (no sign), not '" + text.substr(0, 40) + "'";
        }
        return {};
      },
      "UINT64");
}

/// A finite number in [lo, hi] (or (lo, hi] when lo_open).
inline CLI::Validator finite_in(double lo, double hi, bool lo_open = false) {
  char buf[96];
  std::snprintf(buf, sizeof buf, "%c%g, %g]", lo_open ? '(' : '[', lo, hi);
  const std::string range = buf;
  return CLI::Validator(
      [lo, hi, lo_open, range](std::string& text) -> std::string {
        double v = 0.0;
        const char* end = text.data() + text.size();
        const auto r = std::from_chars(text.data(), end, v);
        const bool above = lo_open ? v > lo : v >= lo;
        if (r.ec != std::errc{} || r.ptr != end || !std::isfinite(v) || !above || !(v <= hi)) {
          return "must be a finite number in " + range + ", not '" + text.substr(0, 40) + "'";
        }
        return {};
      },
      "NUMBER in " + range);
}

}  // namespace starcal::app
