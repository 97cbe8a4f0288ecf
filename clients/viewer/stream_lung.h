// The lung from a live stream through the client SDK's public API: each
// frame is Client::sample() at the frame's display time, written by the SDK
// straight into the viewer's mapped position and normal buffers (model
// space; the registration is the shader's), with the StreamInfo's fiducials
// as markers after the lung's vertices; a new stream generation with another
// topology (a server restarted with another mesh) re-creates them.
#pragma once

#include <chrono>
#include <memory>
#include <optional>
#include <string>

#include "lung_source.h"
#include "lungstream/sdk/client.h"

namespace lungstream::viewer {

struct StreamSourceOptions {
  std::string stream_id;  // empty: the first stream that appears
  std::uint32_t domain = sdk::kDefaultDomain;
  std::string dds_config;
  double wait_s = 10;   // for the first frame, and for frames after a stream goes quiet
  double every_s = 0;   // wall-clock time between displayed frames
};

class StreamLung : public LungSource {
 public:
  // Joins the domain and waits for the first verified frame. Errors: the
  // SDK's (io when DDS cannot start), or no frame within wait_s (io).
  static Result<std::unique_ptr<StreamLung>> open(const StreamSourceOptions& options);

  mesh::Bounds bounds() const override { return first_bounds_; }
  // Frame seq is due at start + seq * every_s; sample() shows the stream at
  // display_ns, or without it at the moment it is called. The displacement
  // is measured from the lowest-volume shape seen in the generation
  // (end-expiration: the lung at rest), copied into the static buffer at
  // each new minimum.
  void wait_until_due(int seq) override;
  Result<DepictedBreath> sample(int seq, std::optional<std::int64_t> display_ns, MeshBuffers& buffers) override;
  std::optional<std::int64_t> now_on_stream_clock() const override;
  std::uint64_t topology_changes() const { return topology_changes_; }

 private:
  StreamLung() = default;
  StreamSourceOptions options_;
  std::unique_ptr<sdk::Client> client_;
  std::chrono::steady_clock::time_point start_;
  mesh::Bounds first_bounds_;
  std::uint64_t generation_ = 0, topology_changes_ = 0;
  // A new generation: the buffers of its topology (kept when it is the same
  // one) and its rest shape sought again. Returns whether they were re-created
  // for a stream that follows another.
  bool follow_generation(const sdk::StreamDescription& stream, MeshBuffers& buffers);

  // The volume of the rest shape in the static buffer; none until the
  // generation's first sample.
  std::optional<double> rest_volume_ml_;
};

}  // namespace lungstream::viewer
