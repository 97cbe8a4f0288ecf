// lungstream-mesh info: what a mesh source holds.
#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>

#include "commands.h"

namespace lungstream::mesh::cli {
namespace {

struct InfoOptions {
  SourceOptions source;
  bool json = false;
};

int run_info(const InfoOptions& options) {
  auto loaded = options.source.open(false);
  if (!loaded) return report(loaded.error());
  const Mesh& m = loaded->mesh;
  const LoadReport& r = loaded->report;
  const Bounds b = bounds(m.positions);
  const bool closed = r.topology.closed();
  const double volume = volume_ml(m);
  if (options.json) {
    nlohmann::json j = {
        {"source", loaded->source},
        {"format", r.format},
        {"vertices", m.vertex_count()},
        {"triangles", m.triangle_count()},
        {"components", r.topology.components},
        {"closed", closed},
        {"manifold", r.topology.manifold()},
        {"volume_ml", closed ? nlohmann::json(volume) : nlohmann::json(nullptr)},
        {"bbox_mm", {{"min", b.min}, {"max", b.max}, {"size", b.extent()}}},
        {"units", units_name(r.units)},
        {"units_guessed", r.units_guessed},
        {"cleaning",
         {{"welded_vertices", r.welded_vertices},
          {"degenerate_removed", r.degenerate_removed},
          {"duplicate_removed", r.duplicate_removed},
          {"triangles_reoriented", r.triangles_reoriented},
          {"components_flipped", r.components_flipped},
          {"boundary_edges", r.topology.boundary_edges},
          {"nonmanifold_edges", r.topology.nonmanifold_edges},
          {"nonmanifold_vertices", r.topology.nonmanifold_vertices}}}};
    std::cout << j.dump(2) << "\n";
  } else {
    const auto e = b.extent();
    std::cout << fmt::format(
        "source      {}\nvertices    {}\ntriangles   {}\ncomponents  {}\nclosed      {}\n"
        "manifold    {}\nvolume      {}\nbbox        [{:.1f}, {:.1f}, {:.1f}] .. [{:.1f}, {:.1f}, {:.1f}] mm"
        " ({:.1f} x {:.1f} x {:.1f})\nunits       {}{}\n",
        loaded->source, m.vertex_count(), m.triangle_count(), r.topology.components, closed ? "yes" : "no",
        r.topology.manifold() ? "yes" : "no", closed ? fmt::format("{:.2f} ml", volume) : "- (open surface)",
        b.min[0], b.min[1], b.min[2], b.max[0], b.max[1], b.max[2], e[0], e[1], e[2], units_name(r.units),
        r.units_guessed ? " (guessed)" : "");
  }
  return kExitOk;
}

}  // namespace

Command add_info_command(CLI::App& program) {
  auto options = std::make_shared<InfoOptions>();
  CLI::App* app = program.add_subcommand("info", "Vertices, triangles, components, closure, volume, bounds");
  options->source.add_to(*app);
  app->add_flag("--json", options->json,
                "Print one JSON object: vertices, triangles, components, closed, manifold, volume_ml "
                "(null when open), bbox_mm, units, format, cleaning");
  return {app, [options] { return run_info(*options); }};
}

}  // namespace lungstream::mesh::cli
