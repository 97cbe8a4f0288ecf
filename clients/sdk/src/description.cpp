// StreamInfo to StreamSummary.
#include "description.h"

namespace lungstream::sdk {

StreamSummary summarize(const v1::StreamInfo& info, std::string server_id) {
  StreamSummary s;
  s.stream_id = info.stream_id();
  s.vertex_count = info.vertex_count();
  s.triangle_count = info.triangle_count();
  s.frame_rate_hz = info.frame_rate_hz();
  s.grid.origin_mm = {info.grid().origin_x_mm(), info.grid().origin_y_mm(),
                      info.grid().origin_z_mm()};
  s.grid.step_mm = info.grid().step_mm();
  s.fiducials.reserve(static_cast<std::size_t>(info.fiducials_size()));
  for (const v1::Fiducial& f : info.fiducials())
    s.fiducials.push_back({f.name(), {f.x_mm(), f.y_mm(), f.z_mm()}});
  const v1::BreathingParameters& b = info.breathing();
  s.breathing = {b.breaths_per_min(), b.inspiratory_expiratory_ratio(),
                 b.functional_residual_capacity_ml(), b.tidal_volume_ml(), b.preset()};
  s.stream_start_time_ns = info.stream_start_time_ns();
  s.server_id = std::move(server_id);
  return s;
}

}  // namespace lungstream::sdk
