// The lung from a mesh source with no server: at rest, or breathing through
// the local model (the PV timeline, the deformation field, the CPU reference
// deformer). Writes the viewer's positions and normals for any instant on
// the model's clock straight into its mapped buffers; the rest shape goes
// into the static buffer once.
#pragma once

#include <memory>
#include <span>
#include <string>
#include <vector>

#include "lungstream/deform/deform.h"
#include "lungstream/mesh/mesh.h"
#include "lungstream/pv/pv.h"
#include "lungstream/result.h"
#include "lung_source.h"

namespace lungstream::viewer {

class LocalLung : public LungSource {
 public:
  // Opens `source` (as lungstream-mesh: builtin[:N] or a file, coordinates
  // kept as the file has them). With a patient it breathes: the mesh must be
  // closed. `fiducials_mm` (model space) are drawn as markers. Errors: the
  // mesh's (one line naming the source) and the model's.
  static Result<std::unique_ptr<LocalLung>> open(const std::string& source, const pv::Patient* breathing,
                                                 unsigned threads, double start_s, double every_s,
                                                 std::vector<Point> fiducials_mm = {});

  const mesh::Mesh& rest() const { return rest_; }
  bool breathes() const { return deformer_ != nullptr; }
  // The breath's period (0 at rest).
  double period_s() const;
  // Writes the positions and normals of every vertex at `time_s` (the
  // deformer's output straight into them); each holds 3 *
  // rest().vertex_count() floats.
  Result<DepictedBreath> fill(double time_s, std::span<float> positions, std::span<float> normals);

  // LungSource: frame seq depicts start_s + seq * every_s on the model's
  // clock; with display times, start_s plus the time since the first one.
  mesh::Bounds bounds() const override { return mesh::bounds(rest_.positions); }
  Result<DepictedBreath> sample(int seq, std::optional<std::int64_t> display_ns, MeshBuffers& buffers) override;
  std::optional<std::int64_t> now_on_stream_clock() const override { return std::nullopt; }

 private:
  LocalLung() = default;
  double start_s_ = 0, every_s_ = 0;
  std::optional<std::int64_t> first_display_ns_;
  mesh::Mesh rest_;
  std::unique_ptr<pv::BreathingTimeline> timeline_;
  std::shared_ptr<const deform::DeformationModel> model_;
  std::unique_ptr<deform::Deformer> deformer_;
  std::vector<Point> fiducials_mm_;
};

}  // namespace lungstream::viewer
