// A subcommand of `starcal`. Each cmd_*.cpp defines one and registers it with
// a static Registration, so adding a command never edits main.cpp.
#pragma once

#include <CLI/CLI.hpp>

#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

namespace starcal::app {

/// Adds its subcommand (options and callback) to the application.
using CommandSetup = std::function<void(CLI::App&)>;

inline std::vector<CommandSetup>& command_registry() {
  static std::vector<CommandSetup> registry;
  return registry;
}

/// The command line as given to main() (recorded in reports).
inline std::vector<std::string>& invocation() {
  static std::vector<std::string> args;
  return args;
}

struct Registration {
  explicit Registration(CommandSetup setup) { command_registry().push_back(std::move(setup)); }
};

/// Thrown by a command's callback to end with a message and a nonzero exit
/// status; main() prints "starcal: <what>" to stderr.
struct CommandError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

}  // namespace starcal::app
