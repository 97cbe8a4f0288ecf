// The subcommands of lungstream-bench. Each registers itself on the program
// and returns what to run when it was the one chosen; the run returns the exit
// code. A new benchmark (deform, stream, ...) is one more add_*_command in its
// own file.
#pragma once

#include <CLI/CLI.hpp>
#include <functional>

#include "lungstream/result.h"

namespace lungstream::bench {

struct Command {
  CLI::App* app = nullptr;
  std::function<int()> run;
};

Command add_codec_command(CLI::App& program);
Command add_deform_command(CLI::App& program);

// Exit codes shared by the commands.
constexpr int kExitOk = 0;
constexpr int kExitFailure = 1;   // I/O, or a measurement that went wrong
constexpr int kExitBadInput = 2;  // invalid parameters or a malformed input file

// Logs `error` as one line and returns the exit code it stands for.
int report(const Error& error);

}  // namespace lungstream::bench
