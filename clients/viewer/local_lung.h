// The lung from a mesh source with no server: at rest, or breathing through
// the local model (the PV timeline, the deformation field, the CPU reference
// deformer). Fills the viewer's vertices for any instant on the model's clock.
#pragma once

#include <memory>
#include <span>
#include <string>
#include <vector>

#include "lungstream/deform/deform.h"
#include "lungstream/mesh/mesh.h"
#include "lungstream/pv/pv.h"
#include "lungstream/result.h"
#include "mesh_buffers.h"

namespace lungstream::viewer {

// What one filled frame depicts.
struct DepictedBreath {
  double time_s = 0;
  double volume_ml = 0;  // the mesh's target volume (its rest volume at rest)
  int phase = -1;        // 0 inhalation, 1 exhalation, -1 at rest
};

class LocalLung {
 public:
  // Opens `source` (as lungstream-mesh: builtin[:N] or a file, coordinates
  // kept as the file has them). With a patient it breathes: the mesh must be
  // closed. Errors: the mesh's (one line naming the source) and the model's.
  static Result<LocalLung> open(const std::string& source, const pv::Patient* breathing, unsigned threads);

  const mesh::Mesh& rest() const { return rest_; }
  bool breathes() const { return deformer_ != nullptr; }
  // The breath's period (0 at rest).
  double period_s() const;
  // Writes positions, normals and the displacement from rest of every vertex
  // at `time_s`; `out` holds rest().vertex_count() vertices.
  Result<DepictedBreath> fill(double time_s, std::span<Vertex> out);

 private:
  LocalLung() = default;
  mesh::Mesh rest_;
  std::unique_ptr<pv::BreathingTimeline> timeline_;
  std::shared_ptr<const deform::DeformationModel> model_;
  std::unique_ptr<deform::Deformer> deformer_;
  std::vector<float> positions_, normals_;
};

}  // namespace lungstream::viewer
