// lungstream-pv: the breathing PV driver from the command line.
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <exception>
#include <iostream>

#include "commands.h"

namespace lungstream::pv::cli {

int report(const Error& error) {
  spdlog::error("{}", error.message);
  return error.code == Error::Code::io ? kExitFailure : kExitBadInput;
}

}  // namespace lungstream::pv::cli

int main(int argc, char** argv) {
  using namespace lungstream::pv::cli;
  auto logger = spdlog::stderr_color_mt("lungstream-pv");
  logger->set_pattern("lungstream-pv: %^%l%$: %v");
  spdlog::set_default_logger(logger);

  CLI::App program{
      "lungstream-pv: the pressure-volume breathing driver (seed paper, eqs. 1-8).\n"
      "Curves over the steps of a breath, the paper's figures, real-time timelines and fits."};
  program.require_subcommand(1);
  program.fallthrough();  // -q works after the subcommand too
  bool quiet = false;
  program.add_flag("-q,--quiet", quiet, "Log only errors");
  const Command commands[] = {add_curve_command(program), add_figure_command(program),
                              add_timeline_command(program), add_fit_command(program)};
  try {
    program.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return program.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return program.exit(e);
  } catch (const CLI::ParseError& e) {
    spdlog::error("{} (see --help)", e.what());
    return kExitBadInput;
  }
  if (quiet) spdlog::set_level(spdlog::level::err);
  try {
    for (const Command& command : commands)
      if (command.app->parsed()) return command.run();
  } catch (const std::exception& e) {
    spdlog::critical("internal error: {}", e.what());
    return kExitFailure;
  }
  return kExitBadInput;
}
