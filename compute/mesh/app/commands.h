// The subcommands of lungstream-mesh. Each registers itself on the program and
// returns what to run when it was the one chosen; the run returns the exit code.
#pragma once

#include <CLI/CLI.hpp>
#include <string>

#include "lungstream/mesh/mesh.h"
#include "lungstream/program/program.h"
#include "lungstream/result.h"

namespace lungstream::mesh::cli {

// Subcommands, exit codes and error reports are the programs' shared ones.
using program::Command;
using program::kExitBadInput;
using program::kExitFailure;
using program::kExitOk;
using program::report;

Command add_info_command(CLI::App& program);
Command add_convert_command(CLI::App& program);
Command add_deform_command(CLI::App& program);

// The source, --units and --allow-outside-references options every command shares.
struct SourceOptions {
  std::string source;
  std::string units = "auto";
  bool allow_outside_references = false;
  void add_to(CLI::App& command);
  // Opens the source (mesh.h, open_source) and logs what cleaning did.
  Result<LoadedMesh> open(bool require_closed) const;
};

}  // namespace lungstream::mesh::cli
