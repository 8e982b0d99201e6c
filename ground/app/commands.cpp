// Every subcommand of `starcal`, in the order `starcal --help` lists them. A
// new command: cmd_<name>.cpp with add_<name>_command(), declared in
// command.hpp, and one line here.
#include "command.hpp"

#include <array>

namespace starcal::app {

namespace {

using CommandSetup = void (*)(CLI::App&);

constexpr std::array<CommandSetup, 10> kCommands{
    add_apply_command,    add_demo_command,     add_export_c_command, add_fit_command,
    add_inspect_command,  add_simulate_command, add_sky_command,
    add_recalibrate_command, add_evaluate_command, add_diff_command,
};

}  // namespace

void add_commands(CLI::App& app) {
  for (const CommandSetup setup : kCommands) setup(app);
}

}  // namespace starcal::app
