// lungstream-mesh: inspect, convert and deform lung meshes.
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <exception>

#include "commands.h"

namespace lungstream::mesh::cli {

int report(const Error& error) {
  spdlog::error("{}", error.message);
  return error.code == Error::Code::io ? kExitFailure : kExitBadInput;
}

void SourceOptions::add_to(CLI::App& command) {
  command.add_option("SOURCE", source, "builtin, builtin:VERTICES (1000-4000000) or a mesh file "
                                       "(OBJ, STL, PLY, glTF, GLB)")
      ->required();
  command.add_option("--units", units, "Units of the file: mm, cm, m or auto (from its size)")
      ->check(CLI::IsMember({"mm", "cm", "m", "auto"}))
      ->capture_default_str();
}

Result<LoadedMesh> SourceOptions::open(bool require_closed) const {
  LoadOptions options;
  options.units = parse_units(units).value();
  options.require_closed = require_closed;
  auto loaded = open_source(source, options);
  if (!loaded) return loaded;
  const LoadReport& r = loaded->report;
  spdlog::info("{}: {} vertices, {} triangles, {} components", source, loaded->mesh.vertex_count(),
               loaded->mesh.triangle_count(), r.topology.components);
  if (r.units_guessed)
    spdlog::info("{}: units {} (guessed: largest extent {:.4g} in file units; set --units to override)",
                 source, units_name(r.units), r.largest_extent);
  if (r.welded_vertices) spdlog::info("{}: welded {} duplicate vertices", source, r.welded_vertices);
  if (r.degenerate_removed || r.duplicate_removed)
    spdlog::info("{}: removed {} degenerate and {} duplicate triangles", source, r.degenerate_removed,
                 r.duplicate_removed);
  if (r.non_triangles_skipped) spdlog::info("{}: skipped {} points and lines", source, r.non_triangles_skipped);
  if (r.triangles_reoriented) spdlog::info("{}: reoriented {} triangles", source, r.triangles_reoriented);
  if (r.components_flipped) spdlog::info("{}: turned {} inside-out components", source, r.components_flipped);
  if (!r.topology.closed())
    spdlog::warn("{}: open surface ({} boundary, {} non-manifold edges): it has no volume", source,
                 r.topology.boundary_edges, r.topology.nonmanifold_edges);
  return loaded;
}

}  // namespace lungstream::mesh::cli

int main(int argc, char** argv) {
  using namespace lungstream::mesh::cli;
  auto logger = spdlog::stderr_color_mt("lungstream-mesh");
  logger->set_pattern("lungstream-mesh: %^%l%$: %v");
  spdlog::set_default_logger(logger);

  CLI::App program{
      "lungstream-mesh: lung surface meshes and the deformation model.\n"
      "A SOURCE is builtin[:VERTICES] (the procedural 2400 ml pair of lungs) or a mesh file."};
  program.require_subcommand(1);
  bool quiet = false;
  program.add_flag("-q,--quiet", quiet, "Log only errors");
  const Command commands[] = {add_info_command(program), add_convert_command(program),
                              add_deform_command(program)};
  try {
    program.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return program.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return program.exit(e);
  } catch (const CLI::ParseError& e) {
    spdlog::error("{} (see --help)", e.what());
    return kExitBadInput;
  }
  if (quiet) spdlog::set_level(spdlog::level::err);
  try {
    for (const Command& command : commands)
      if (command.app->parsed()) return command.run();
  } catch (const std::exception& e) {
    spdlog::critical("internal error: {}", e.what());
    return kExitFailure;
  }
  return kExitBadInput;
}
