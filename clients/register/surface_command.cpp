// lungstream-register surface: ICP of a measured point cloud to the model
// surface, from identity or the fiducials command's transform.
#include <spdlog/spdlog.h>

#include <iostream>

#include "commands.h"
#include "lungstream/mesh/mesh.h"
#include "point_cloud.h"

namespace lungstream::register_cli {
namespace {

struct SurfaceOptions {
  std::string mesh, points, init;
  bool json = false;
  sdk::IcpOptions icp;
};

int run(const SurfaceOptions& o) {
  auto mesh = mesh::open_source(o.mesh, mesh::LoadOptions{});
  if (!mesh) return program::report(mesh.error());
  auto cloud = read_point_cloud(o.points);
  if (!cloud) return program::report(cloud.error());
  sdk::RigidTransform initial;
  if (!o.init.empty()) {
    auto read = read_transform_json(o.init);
    if (!read) return program::report(read.error());
    initial = *read;
  }
  const sdk::SurfaceModel model{std::move(mesh->mesh.positions), std::move(mesh->mesh.indices)};
  const auto fit = sdk::refine_on_surface(model, *cloud, initial, o.icp);
  if (!fit) return report({fit.error().code, o.points + ": " + fit.error().message});
  spdlog::info("{} ({} vertices) and {} ({} points): {} iterations", o.mesh, model.positions_mm.size() / 3,
               o.points, cloud->size() / 3, fit->iterations);
  if (!fit->converged) spdlog::warn("ICP did not converge in {} iterations", fit->iterations);
  if (o.json) {
    nlohmann::json j = transform_json(fit->model_to_world);
    j["rms_mm"] = fit->rms_mm;
    j["inlier_fraction"] = fit->inlier_fraction;
    j["iterations"] = fit->iterations;
    j["converged"] = fit->converged;
    std::cout << j.dump() << "\n";
  } else {
    const sdk::RigidTransform& t = fit->model_to_world;
    std::cout << fmt::format(
        "rotation {:.3f} deg, translation_mm [{:.3f}, {:.3f}, {:.3f}]\nRMS {:.3f} mm, inliers {:.1f}%, "
        "{} iterations, {}\n",
        t.rotation_angle_deg(), t.translation_mm[0], t.translation_mm[1], t.translation_mm[2], fit->rms_mm,
        100.0 * fit->inlier_fraction, fit->iterations, fit->converged ? "converged" : "not converged");
  }
  return kExitOk;
}

}  // namespace

Command add_surface_command(CLI::App& program) {
  auto options = std::make_shared<SurfaceOptions>();
  CLI::App* app = program.add_subcommand(
      "surface", "Refine a registration by point-to-plane ICP of a measured cloud to the model surface");
  app->add_option("--mesh", options->mesh, "The model: builtin[:VERTICES] or a mesh file (as lungstream-mesh)")
      ->required();
  app->add_option("--points", options->points, "The measured cloud (world mm): CLOUD.ply or CLOUD.csv (x_mm,y_mm,z_mm)")
      ->required();
  app->add_option("--init", options->init, "Start from this transform (the JSON `fiducials --json` writes)");
  app->add_option("--max-iterations", options->icp.max_iterations, "Iteration limit")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app->add_option("--trim", options->icp.trim_fraction,
                  "Fraction of the closest correspondences kept (partial overlap)")
      ->check(CLI::Range(0.01, 1.0))
      ->capture_default_str();
  app->add_option("--max-distance-mm", options->icp.max_distance_mm, "Farthest correspondence used")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app->add_flag("--json", options->json, "Print one JSON object");
  return {app, [options] { return run(*options); }};
}

}  // namespace lungstream::register_cli
