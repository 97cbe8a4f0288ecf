// The subcommands of lungstream-mesh. Each registers itself on the program and
// returns what to run when it was the one chosen; the run returns the exit code.
#pragma once

#include <CLI/CLI.hpp>
#include <functional>
#include <string>

#include "lungstream/mesh/mesh.h"
#include "lungstream/result.h"

namespace lungstream::mesh::cli {

struct Command {
  CLI::App* app = nullptr;
  std::function<int()> run;
};

Command add_info_command(CLI::App& program);
Command add_convert_command(CLI::App& program);
Command add_deform_command(CLI::App& program);

// Exit codes shared by the commands.
constexpr int kExitOk = 0;
constexpr int kExitFailure = 1;   // I/O: a file that cannot be read or written
constexpr int kExitBadInput = 2;  // invalid options or an unusable mesh

// Logs `error` as one line and returns the exit code it stands for.
int report(const Error& error);

// The source and --units options every command shares.
struct SourceOptions {
  std::string source;
  std::string units = "auto";
  void add_to(CLI::App& command);
  // Opens the source (mesh.h, open_source) and logs what cleaning did.
  Result<LoadedMesh> open(bool require_closed) const;
};

}  // namespace lungstream::mesh::cli
