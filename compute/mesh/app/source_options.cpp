// The SOURCE, --units and --allow-outside-references options every
// lungstream-mesh command shares.
#include <spdlog/spdlog.h>

#include "commands.h"

namespace lungstream::mesh::cli {

void SourceOptions::add_to(CLI::App& command) {
  command
      .add_option("SOURCE", source,
                  "builtin, builtin:VERTICES (1000-4000000) or a mesh file "
                  "(OBJ, STL, PLY, glTF, GLB)")
      ->required();
  command.add_option("--units", units, "Units of the file: mm, cm, m or auto (from its size)")
      ->check(CLI::IsMember({"mm", "cm", "m", "auto"}))
      ->capture_default_str();
  command.add_flag("--allow-outside-references", allow_outside_references,
                   "Read the files a glTF or OBJ refers to even outside the mesh's folder "
                   "(only for files you trust)");
}

Result<LoadedMesh> SourceOptions::open(bool require_closed) const {
  LoadOptions options;
  options.units = parse_units(units).value();
  options.require_closed = require_closed;
  options.allow_outside_references = allow_outside_references;
  auto loaded = open_source(source, options);
  if (!loaded) return loaded;
  const LoadReport& r = loaded->report;
  if (r.format_differs_from_name)
    spdlog::warn("{}: the content is {}, whatever the name says: read as {}", source, r.format, r.format);
  for (const std::string& refused : r.references_refused)
    spdlog::warn("{}: did not open {}: outside the mesh's folder or not a regular file", source, refused);
  spdlog::info("{}: {} vertices, {} triangles, {} components", source, loaded->mesh.vertex_count(),
               loaded->mesh.triangle_count(), r.topology.components);
  if (r.units_guessed)
    spdlog::info(
        "{}: units {} (guessed: largest extent {:.4g} in file units; set --units to override)",
        source, units_name(r.units), r.largest_extent);
  if (r.welded_vertices)
    spdlog::info("{}: welded {} duplicate vertices", source, r.welded_vertices);
  if (r.degenerate_removed || r.duplicate_removed)
    spdlog::info("{}: removed {} degenerate and {} duplicate triangles", source,
                 r.degenerate_removed, r.duplicate_removed);
  if (r.non_triangles_skipped)
    spdlog::info("{}: skipped {} points and lines", source, r.non_triangles_skipped);
  if (r.triangles_reoriented)
    spdlog::info("{}: reoriented {} triangles", source, r.triangles_reoriented);
  if (r.components_flipped)
    spdlog::info("{}: turned {} inside-out components", source, r.components_flipped);
  if (!r.topology.closed())
    spdlog::warn("{}: open surface ({} boundary, {} non-manifold edges): it has no volume", source,
                 r.topology.boundary_edges, r.topology.nonmanifold_edges);
  return loaded;
}

}  // namespace lungstream::mesh::cli
