// The subcommands of lungstream-bench. Each registers itself on the program
// and returns what to run when it was the one chosen; the run returns the exit
// code. A new benchmark (deform, stream, ...) is one more add_*_command in its
// own file.
#pragma once

#include <CLI/CLI.hpp>

#include "lungstream/program/program.h"
#include "lungstream/result.h"

namespace lungstream::bench {

// Subcommands, exit codes and error reports are the programs' shared ones.
using program::Command;
using program::kExitBadInput;
using program::kExitFailure;
using program::kExitOk;
using program::report;

Command add_codec_command(CLI::App& program);
Command add_deform_command(CLI::App& program);
Command add_stream_command(CLI::App& program);
Command add_present_command(CLI::App& program);

}  // namespace lungstream::bench
