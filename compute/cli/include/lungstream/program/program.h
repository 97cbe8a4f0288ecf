// What every lungstream command-line program shares: subcommands, exit codes,
// one-line error reports, and a main() that parses and dispatches.
#pragma once

#include <CLI/CLI.hpp>
#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include "lungstream/result.h"

namespace lungstream::program {

// A subcommand: registered on the program, run when it was the one chosen.
// The run returns the exit code.
struct Command {
  CLI::App* app = nullptr;
  std::function<int()> run;
};

constexpr int kExitOk = 0;
constexpr int kExitFailure = 1;   // I/O: a file or device that could not be used
constexpr int kExitBadInput = 2;  // invalid options or unusable input

// Logs `error` as one line and returns the exit code it stands for.
int report(const Error& error);

// The whole main(): logs to stderr as "NAME: level: message", registers the
// subcommands through `add_commands`, parses (-q/--quiet anywhere), runs the
// chosen one. A program without subcommands registers its options on the
// root app and returns one Command whose app is that root. Parse errors exit
// 2; an exception escaping a command is logged as an internal error and exits 1.
int run_program(std::string_view name, const std::string& description, int argc, char** argv,
                const std::function<std::vector<Command>(CLI::App&)>& add_commands);

}  // namespace lungstream::program
