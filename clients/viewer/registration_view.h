// The registration applied: the model (the mesh file's or the stream's
// coordinates, LPS mm) is drawn in the world at model_to_world, the view
// being in world space; without --registration the two spaces are one.
#pragma once

#include "camera.h"
#include "lungstream/sdk/registration.h"

namespace lungstream::viewer {

// world = scale * rotation * model + translation_mm, as a matrix.
Matrix4 world_from_model(const sdk::RigidTransform& model_to_world);

// The box around `model_box`'s eight corners once placed in the world (what
// the default camera frames).
mesh::Bounds world_bounds(const mesh::Bounds& model_box, const Matrix4& world_from_model);

}  // namespace lungstream::viewer
