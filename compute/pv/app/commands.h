// The subcommands of lungstream-pv. Each registers itself on the program and
// returns what to run when it was the one chosen; the run returns the exit code.
#pragma once

#include <CLI/CLI.hpp>

#include "lungstream/program/program.h"
#include "lungstream/result.h"

namespace lungstream::pv::cli {

// Subcommands, exit codes and error reports are the programs' shared ones.
using program::Command;
using program::kExitBadInput;
using program::kExitFailure;
using program::kExitOk;
using program::report;

Command add_curve_command(CLI::App& program);
Command add_figure_command(CLI::App& program);
Command add_timeline_command(CLI::App& program);
Command add_fit_command(CLI::App& program);
Command add_track_command(CLI::App& program);

}  // namespace lungstream::pv::cli
