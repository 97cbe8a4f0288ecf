// lungstream-register fiducials: the paired-point registration of a model's
// fiducials to the same fiducials measured in the world.
#include <spdlog/spdlog.h>

#include <charconv>
#include <iostream>

#include "commands.h"

namespace lungstream::register_cli {
namespace {

struct FiducialsOptions {
  std::string model_csv, measured_csv, target;
  bool scale = false, json = false;
  double fle_mm = 0.0;
};

Result<sdk::Point3> parse_target(const std::string& text) {
  sdk::Point3 p{};
  const char* at = text.data();
  const char* end = text.data() + text.size();
  for (std::size_t axis = 0; axis < 3; ++axis) {
    const auto [next, ec] = std::from_chars(at, end, p[axis]);
    if (ec != std::errc() || !std::isfinite(p[axis]) || (axis < 2 ? next == end || *next != ',' : next != end))
      return invalid_argument("--target '" + text + "': expected x,y,z in model millimetres");
    at = next + 1;
  }
  return p;
}

nlohmann::json result_json(const sdk::FiducialRegistration& fit, const sdk::Point3& target) {
  nlohmann::json j = transform_json(fit.model_to_world);
  j["fre_mm"] = fit.fre_mm;
  nlohmann::json residuals = nlohmann::json::object(), loo = nlohmann::json::object();
  for (const sdk::FiducialResidual& r : fit.residuals) {
    residuals[r.name] = r.residual_mm;
    loo[r.name] = r.leave_one_out_mm < 0.0 ? nlohmann::json() : nlohmann::json(r.leave_one_out_mm);
  }
  j["residuals_mm"] = residuals;
  j["leave_one_out_mm"] = loo;
  j["target_mm"] = target;
  j["predicted_tre_mm"] = fit.predicted_tre_mm(target);
  j["fle_rms_mm"] = fit.fle_rms_mm;
  j["fle_estimated"] = fit.fle_estimated;
  j["fiducials_used"] = fit.fiducials_used();
  j["outliers"] = fit.outliers();
  return j;
}

void print_table(const sdk::FiducialRegistration& fit, const sdk::Point3& target) {
  const sdk::RigidTransform& t = fit.model_to_world;
  std::cout << fmt::format("rotation {:.3f} deg, translation_mm [{:.3f}, {:.3f}, {:.3f}], scale {:.6f}\n",
                           t.rotation_angle_deg(), t.translation_mm[0], t.translation_mm[1],
                           t.translation_mm[2], t.scale);
  std::cout << fmt::format("FRE {:.3f} mm over {} fiducials; FLE {:.3f} mm ({})\n", fit.fre_mm,
                           fit.fiducials_used(), fit.fle_rms_mm, fit.fle_estimated ? "estimated" : "given");
  std::cout << fmt::format("predicted TRE at [{:.1f}, {:.1f}, {:.1f}]: {:.3f} mm\n", target[0], target[1],
                           target[2], fit.predicted_tre_mm(target));
  for (const sdk::FiducialResidual& r : fit.residuals)
    std::cout << fmt::format("  {:<24} residual {:8.3f} mm  leave-one-out {:>8}{}\n", r.name, r.residual_mm,
                             r.leave_one_out_mm < 0 ? "-" : fmt::format("{:.3f}", r.leave_one_out_mm),
                             r.outlier ? "  OUTLIER" : "");
}

int run(const FiducialsOptions& o) {
  auto model = sdk::read_fiducials_csv(o.model_csv);
  if (!model) return report(model.error());
  auto measured = sdk::read_fiducials_csv(o.measured_csv);
  if (!measured) return report(measured.error());
  sdk::PairedPointOptions options;
  options.estimate_scale = o.scale;
  options.weights = measured->weights;
  options.fle_rms_mm = o.fle_mm;
  const auto fit = sdk::register_fiducials(model->fiducials, measured->fiducials, options);
  if (!fit) return report({fit.error().code, o.measured_csv + ": " + fit.error().message});
  sdk::Point3 target = fit->centroid_mm;
  if (!o.target.empty()) {
    const auto parsed = parse_target(o.target);
    if (!parsed) return program::report(parsed.error());
    target = *parsed;
  }
  for (const sdk::FiducialResidual& r : fit->residuals)
    if (r.outlier)
      spdlog::warn("fiducial '{}' is an outlier: the others put it {:.2f} mm from where it was measured",
                   r.name, r.leave_one_out_mm);
  if (o.json)
    std::cout << result_json(*fit, target).dump() << "\n";
  else
    print_table(*fit, target);
  return kExitOk;
}

}  // namespace

Command add_fiducials_command(CLI::App& program) {
  auto options = std::make_shared<FiducialsOptions>();
  CLI::App* app = program.add_subcommand(
      "fiducials", "Paired-point registration of model fiducials to measured ones (matched by name)");
  app->add_option("--model", options->model_csv, "Model fiducials, CSV name,x_mm,y_mm,z_mm (model space)")
      ->required();
  app->add_option("--measured", options->measured_csv,
                  "Measured fiducials, CSV name,x_mm,y_mm,z_mm[,weight] (world space)")
      ->required();
  app->add_flag("--scale", options->scale, "Fit a uniform scale as well");
  app->add_option("--fle-mm", options->fle_mm,
                  "The tracker's RMS fiducial localization error (default: estimated from the FRE)")
      ->check(CLI::NonNegativeNumber);
  app->add_option("--target", options->target,
                  "x,y,z (model mm) to predict the TRE at (default: the fiducials' centroid)");
  app->add_flag("--json", options->json, "Print one JSON object");
  return {app, [options] { return run(*options); }};
}

}  // namespace lungstream::register_cli
