#include "lungstream/program/program.h"

#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <exception>

namespace lungstream::program {

int report(const Error& error) {
  spdlog::error("{}", error.message);
  return error.code == Error::Code::io ? kExitFailure : kExitBadInput;
}

int run_program(std::string_view name, const std::string& description, int argc, char** argv,
                const std::function<std::vector<Command>(CLI::App&)>& add_commands) {
  auto logger = spdlog::stderr_color_mt(std::string(name));
  logger->set_pattern(std::string(name) + ": %^%l%$: %v");
  spdlog::set_default_logger(logger);

  CLI::App app{description};
  app.fallthrough();  // -q works after the subcommand too
  bool quiet = false;
  app.add_flag("-q,--quiet", quiet, "Log only errors");
  const std::vector<Command> commands = add_commands(app);
  const bool single = commands.size() == 1 && commands.front().app == &app;
  if (!single) app.require_subcommand(1);
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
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

}  // namespace lungstream::program
