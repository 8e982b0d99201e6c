// starcal: star-tracker calibration on the ground, and the flight runtime's
// table tools. The subcommands are listed in commands.cpp.
#include "command.hpp"

#include <exception>
#include <iostream>
#include <new>
#include <string>

#include "starcal/ground/table/report_trace.hpp"

int main(int argc, char** argv) {
  CLI::App app{"starcal: net zone-division star tracker calibration (Jin He et al. 2017)"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "starcal " + std::string(starcal::ground::starcal_version()));
  starcal::app::invocation().assign(argv, argv + argc);
  starcal::app::add_commands(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const std::bad_alloc&) {
    // Inputs are read with bounds, so this is a machine short of memory for a
    // large but legitimate input; say so in words, not as the library's text.
    std::cerr << "starcal: out of memory while running the command; nothing written\n";
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "starcal: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
