#include "trace_csv.h"

#include <array>

namespace lungstream::client {

double enclosed_volume_ml(std::span<const float> p, std::span<const std::uint32_t> indices) {
  const std::size_t vertices = p.size() / 3;
  double six_volume = 0.0;
  for (std::size_t t = 0; t + 2 < indices.size(); t += 3) {
    std::array<const float*, 3> v{};
    for (std::size_t k = 0; k < 3; ++k) {
      if (indices[t + k] >= vertices) return 0.0;  // the SDK checks; never trust a count twice
      v[k] = &p[3 * static_cast<std::size_t>(indices[t + k])];
    }
    const double ax = v[0][0], ay = v[0][1], az = v[0][2];
    const double bx = v[1][0], by = v[1][1], bz = v[1][2];
    const double cx = v[2][0], cy = v[2][1], cz = v[2][2];
    six_volume += ax * (by * cz - bz * cy) - ay * (bx * cz - bz * cx) + az * (bx * cy - by * cx);
  }
  return six_volume / 6.0 / 1000.0;  // mm^3 to ml
}

Result<TraceCsv> TraceCsv::open(const std::string& path) {
  TraceCsv out;
  out.path_ = path;
  out.file_.reset(std::fopen(path.c_str(), "w"));
  if (!out.file_) return io_error("--trace-csv: cannot write " + path);
  if (std::fputs("seq,depicts_time_s,volume_ml,phase,mesh_volume_ml\n", out.file_.get()) < 0)
    return io_error("--trace-csv: cannot write " + path);
  return out;
}

void TraceCsv::write(const sdk::Frame& f) {
  const int phase = f.phase == sdk::BreathingPhase::inhalation   ? 0
                    : f.phase == sdk::BreathingPhase::exhalation ? 1
                                                                 : -1;
  const double mesh_ml = enclosed_volume_ml(f.positions_mm, f.stream->indices);
  if (std::fprintf(file_.get(), "%llu,%.9f,%.6f,%d,%.6f\n",
                   static_cast<unsigned long long>(f.seq),
                   static_cast<double>(f.depicts_time_ns) / 1e9, f.volume_ml, phase, mesh_ml) < 0)
    failed_ = true;
}

Status TraceCsv::close() {
  const bool flushed = std::fflush(file_.get()) == 0;
  file_.reset();
  if (failed_ || !flushed) return io_error("--trace-csv: writing " + path_ + " failed");
  return Ok{};
}

}  // namespace lungstream::client
