// lungstream-server: one breathing-lung stream over Cyclone DDS. The program
// has no subcommands, so it sets up logging and the exit codes of
// lungstream::program itself rather than through run_program.
#include <google/protobuf/stubs/logging.h>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <exception>
#include <iostream>
#include <string>
#include <vector>

#include "config.h"
#include "lungstream/program/program.h"
#include "server.h"
#include "stop_signal.h"

namespace {

// libprotobuf writes a line to stderr for every hostile string field it
// parses (invalid UTF-8), so one client could flood the log. Those messages
// are rejected, counted and logged once a second by the control handler;
// protobuf's own words go to the debug level.
void protobuf_log(google::protobuf::LogLevel, const char* file, int line,
                  const std::string& message) {
  spdlog::debug("protobuf ({}:{}): {}", file, line, message);
}

}  // namespace

int main(int argc, char** argv) {
  using namespace lungstream;
  auto logger = spdlog::stderr_color_mt("lungstream-server");
  logger->set_pattern("lungstream-server: %^%l%$: %v");
  spdlog::set_default_logger(logger);
  google::protobuf::SetLogHandler(protobuf_log);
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
