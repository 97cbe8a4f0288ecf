#include "world_registration.h"

#include <spdlog/spdlog.h>

namespace lungstream::client {

Result<WorldRegistration> WorldRegistration::open(const std::string& csv) {
  auto table = sdk::read_fiducials_csv(csv);
  if (!table)
    return Error{table.error().code == sdk::ErrorCode::io ? Error::Code::io : Error::Code::parse,
                 "--register-fiducials " + table.error().message};
  return WorldRegistration(csv, std::move(table).value());
}

Result<bool> WorldRegistration::update(const sdk::StreamDescription& stream) {
  if (current_ && stream.generation == generation_) return false;
  sdk::PairedPointOptions options;
  options.weights = measured_.weights;
  auto fit = sdk::register_fiducials(stream.fiducials, measured_.fiducials, options);
  if (!fit)
    return parse_error("--register-fiducials " + csv_ + " against stream '" + stream.stream_id +
                       "': " + fit.error().message);
  current_ = std::move(fit).value();
  generation_ = stream.generation;
  spdlog::info("registered to the world: FRE {:.2f} mm over {} fiducials, predicted TRE {:.2f} mm at "
               "their centroid",
               current_->fre_mm, current_->fiducials_used(), current_->predicted_tre_mm(current_->centroid_mm));
  for (const sdk::FiducialResidual& r : current_->residuals)
    if (r.outlier)
      spdlog::warn("fiducial '{}' is an outlier: the others put it {:.2f} mm from where it was measured",
                   r.name, r.leave_one_out_mm);
  return true;
}

std::vector<float> WorldRegistration::to_world(std::span<const float> p) const {
  return place(p, current_->model_to_world);
}

std::vector<float> WorldRegistration::place(std::span<const float> p, const sdk::RigidTransform& model_to_world) {
  std::vector<float> out(p.size());
  for (std::size_t i = 0; i + 2 < p.size(); i += 3) {
    const sdk::Point3 w = model_to_world.apply(
        {static_cast<double>(p[i]), static_cast<double>(p[i + 1]), static_cast<double>(p[i + 2])});
    for (std::size_t a = 0; a < 3; ++a) out[i + a] = static_cast<float>(w[a]);
  }
  return out;
}

nlohmann::json WorldRegistration::summary() const {
  if (!current_) return nullptr;
  return {{"fre_mm", current_->fre_mm},
          {"predicted_tre_mm", current_->predicted_tre_mm(current_->centroid_mm)},
          {"fiducials_used", current_->fiducials_used()},
          {"outliers", current_->outliers()},
          {"generation", generation_}};
}

}  // namespace lungstream::client
