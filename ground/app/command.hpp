// The subcommands of `starcal`. Each cmd_<name>.cpp defines one
// add_<name>_command(); commands.cpp lists them all, in one place.
#pragma once

#include <CLI/CLI.hpp>

#include <stdexcept>
#include <string>
#include <vector>

namespace starcal::app {

/// Adds its subcommand (options and callback) to the application.
void add_apply_command(CLI::App& app);
void add_demo_command(CLI::App& app);
void add_export_c_command(CLI::App& app);
void add_fit_command(CLI::App& app);
void add_inspect_command(CLI::App& app);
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

}  // namespace starcal::app
