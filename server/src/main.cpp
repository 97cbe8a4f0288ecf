// lungstream-server: one breathing-lung stream over Cyclone DDS. The program
// has no subcommands, so it sets up logging and the exit codes of
// lungstream::program itself rather than through run_program.
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <exception>
#include <iostream>
#include <string>
#include <vector>

#include "config.h"
#include "lungstream/program/program.h"
#include "lungstream/proto/proto.h"
#include "server.h"
#include "stop_signal.h"

int main(int argc, char** argv) {
  using namespace lungstream;
  auto logger = spdlog::stderr_color_mt("lungstream-server");
  logger->set_pattern("lungstream-server: %^%l%$: %v");
  spdlog::set_default_logger(logger);
  // Hostile control strings must not flood stderr; the handler counts them.
  proto::route_protobuf_log_to_debug();
  try {
    // First, so a signal during the model build already stops cleanly.
    auto stop = server::StopSignal::install();
    if (!stop) return program::report(stop.error());

    const std::vector<std::string> args(argv, argv + argc);
    auto parsed = server::parse_command_line(args, std::cout);
    if (!parsed) return program::report(parsed.error());
    if (!parsed->has_value()) return program::kExitOk;  // --help
    const server::ServerConfig& config = **parsed;
    if (config.quiet) spdlog::set_level(spdlog::level::err);
    spdlog::info("{}", server::describe(config));
    return server::run_server(config, *stop);
  } catch (const std::exception& e) {
    spdlog::critical("internal error: {}", e.what());
    return program::kExitFailure;
  }
}
