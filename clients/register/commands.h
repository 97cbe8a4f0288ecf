// The subcommands of lungstream-register, and what they share: SDK errors as
// the programs' one-line reports, and transforms as JSON.
#pragma once

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>
#include <string>

#include "lungstream/program/program.h"
#include "lungstream/result.h"
#include "lungstream/sdk/registration.h"
#include "transform_file.h"

namespace lungstream::register_cli {

using program::Command;
using program::kExitBadInput;
using program::kExitFailure;
using program::kExitOk;

Command add_fiducials_command(CLI::App& program);
Command add_surface_command(CLI::App& program);

// An SDK error as the programs report it (io exits 1, the rest 2).
int report(const sdk::Error& error);

// rotation (three rows), translation_mm, scale.
nlohmann::json transform_json(const sdk::RigidTransform& t);

}  // namespace lungstream::register_cli
