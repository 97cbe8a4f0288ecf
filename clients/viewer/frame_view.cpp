#include "frame_view.h"

#include <spdlog/spdlog.h>

#include <fstream>

#include "local_lung.h"
#include "stream_lung.h"

namespace lungstream::viewer {

Result<std::unique_ptr<LungSource>> open_lung_source(const ViewOptions& options, const ViewSetup& setup) {
  if (options.mesh.empty()) {
    StreamSourceOptions stream{options.stream_id, options.domain, options.dds_config, options.wait_s, options.every_s};
    auto lung = StreamLung::open(stream);
    if (!lung) return lung.error();
    return std::unique_ptr<LungSource>(std::move(lung).value());
  }
  std::optional<pv::Patient> patient;
  if (options.breathe) {
    auto built = options.patient.build();
    if (!built) return built.error();
    patient = *built;
  }
  auto lung = LocalLung::open(options.mesh, patient ? &*patient : nullptr, options.threads, options.start_s,
                              options.every_s, setup.fiducials_mm);
  if (!lung) return lung.error();
  return std::unique_ptr<LungSource>(std::move(lung).value());
}

Result<DepictedBreath> sample_frame(LungSource& lung, int seq, MeshBuffers& buffers, FrameStats& stats,
                                    std::optional<std::int64_t> display_ns) {
  if (!display_ns) lung.wait_until_due(seq);
  const auto start = std::chrono::steady_clock::now();
  auto depicted = lung.sample(seq, display_ns, buffers);
  if (!depicted) return depicted;
  stats.add_sample_ms(ms_since(start));
  if (depicted->topology_changed) {
    stats.add_topology_change();
    spdlog::info("frame {}: the stream's topology changed: buffers re-created for {} vertices", seq,
                 buffers.vertex_count());
  }
  return depicted;
}

ViewConstants view_constants(const Matrix4& eye_from_world, const Matrix4& world_from_model, const FieldOfView& fov,
                             ColourMode colour, const ViewOptions& options, int phase) {
  // The shaders work in the vertices' (model) space: the eye is placed there
  // too, which keeps the head light's angles under a similarity transform.
  const Matrix4 eye_from_model = multiply(eye_from_world, world_from_model);
  const Matrix4 clip = multiply(projection(fov, options.near_mm, options.far_mm), eye_from_model);
  ViewConstants c{};
  for (std::size_t r = 0; r < 4; ++r)
    for (std::size_t col = 0; col < 4; ++col) c.clip_from_world[col * 4 + r] = float(clip[r * 4 + col]);
  const auto eye = eye_position(eye_from_model);
  c.eye_world = {float(eye[0]), float(eye[1]), float(eye[2]), 1.0f};
  c.params = {float(int(colour)), float(phase == 1 ? 1 : 0), float(options.displacement_max_mm),
              float(options.alpha)};
  return c;
}

void count_submission(const LungSource& lung, const DepictedBreath& depicted, FrameStats& stats) {
  const std::optional<std::int64_t> now = lung.now_on_stream_clock();
  if (depicted.stream_time_ns && now) stats.add_depicts_to_submit_ms(double(*now - *depicted.stream_time_ns) * 1e-6);
}

Status write_stats(const std::string& path, const FrameStats& stats, const std::string& device) {
  nlohmann::json json = stats.to_json();
  json["device"] = device;
  std::ofstream out(path);
  out << json.dump() << "\n";
  if (!out) return io_error(path + ": cannot write");
  return Ok{};
}

double ms_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
}

}  // namespace lungstream::viewer
