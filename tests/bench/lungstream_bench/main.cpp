// lungstream-bench: measurements of the modules, as tables or JSON.
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <exception>

#include "commands.h"

namespace lungstream::bench {

int report(const Error& error) {
  spdlog::error("{}", error.message);
  return error.code == Error::Code::io ? kExitFailure : kExitBadInput;
}

}  // namespace lungstream::bench

int main(int argc, char** argv) {
  using namespace lungstream::bench;
  auto logger = spdlog::stderr_color_mt("lungstream-bench");
  logger->set_pattern("lungstream-bench: %^%l%$: %v");
  spdlog::set_default_logger(logger);

  CLI::App program{"lungstream-bench: measurements of lungstream's modules (tables, or --json)."};
  program.require_subcommand(1);
  program.fallthrough();  // -q works after the subcommand too
  bool quiet = false;
  program.add_flag("-q,--quiet", quiet, "Log only errors");
  const Command commands[] = {add_codec_command(program), add_deform_command(program)};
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
