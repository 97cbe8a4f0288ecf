// --register-fiducials: the followed stream's model fiducials registered to
// the same fiducials measured in the world, once per stream generation, so
// recorded frames are written in world coordinates.
#pragma once

#include <nlohmann/json.hpp>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "lungstream/result.h"
#include "lungstream/sdk/registration.h"
#include "lungstream/sdk/stream.h"

namespace lungstream::client {

class WorldRegistration {
 public:
  // Reads WORLD.csv (name,x_mm,y_mm,z_mm[,weight]). Errors: io when it cannot
  // be read, parse when it is malformed (the line named).
  static Result<WorldRegistration> open(const std::string& csv);

  // Registers to `stream`'s fiducials unless done for its generation; true
  // when it did. Error (parse): the SDK refused (names that do not match the
  // stream's, too few, collinear, ...), the file and stream named.
  Result<bool> update(const sdk::StreamDescription& stream);
  const sdk::FiducialRegistration* current() const { return current_ ? &*current_ : nullptr; }

  // Model positions (3 floats a vertex) in the world, by the current
  // registration. Precondition: current().
  std::vector<float> to_world(std::span<const float> positions_mm) const;
  // The same by any transform (the registration moved by --marker-poses).
  static std::vector<float> place(std::span<const float> positions_mm, const sdk::RigidTransform& model_to_world);
  // fre_mm, predicted_tre_mm (at the fiducials' centroid), fiducials_used,
  // outliers, generation; null before a registration.
  nlohmann::json summary() const;

 private:
  explicit WorldRegistration(std::string csv, sdk::FiducialTable measured)
      : csv_(std::move(csv)), measured_(std::move(measured)) {}
  std::string csv_;
  sdk::FiducialTable measured_;
  std::uint64_t generation_ = 0;
  std::optional<sdk::FiducialRegistration> current_;
};

}  // namespace lungstream::client
