// The subcommands of lungstream-pv. Each registers itself on the program and
// returns what to run when it was the one chosen; the run returns the exit code.
#pragma once

#include <CLI/CLI.hpp>
#include <functional>

#include "lungstream/result.h"

namespace lungstream::pv::cli {

struct Command {
  CLI::App* app = nullptr;
  std::function<int()> run;
};

Command add_curve_command(CLI::App& program);
Command add_figure_command(CLI::App& program);
Command add_timeline_command(CLI::App& program);
Command add_fit_command(CLI::App& program);

// Exit codes shared by the commands.
constexpr int kExitOk = 0;
constexpr int kExitFailure = 1;   // I/O, plotting
constexpr int kExitBadInput = 2;  // invalid parameters or a malformed input file

// Logs `error` as one line and returns the exit code it stands for.
int report(const Error& error);

}  // namespace lungstream::pv::cli
