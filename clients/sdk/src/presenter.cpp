#include "presenter.h"

#include <cmath>
#include <string>

#include "vertex_convention.h"

namespace lungstream::sdk {
namespace {

Error too_small(const char* what, std::size_t capacity, std::size_t needed) {
  return {ErrorCode::invalid_argument, std::string("sample: the ") + what + " buffer holds " +
                                           std::to_string(capacity) + " floats, the frame needs " +
                                           std::to_string(needed)};
}

double lerp(double a, double b, double t) { return a + t * (b - a); }

// Why a registration cannot place vertices, or empty when it can.
std::string check_registration(const RigidTransform* t) {
  if (!t) return {};
  for (const auto& row : t->rotation)
    for (const double v : row)
      if (!std::isfinite(v)) return "has a non-finite rotation";
  for (const double v : t->translation_mm)
    if (!std::isfinite(v)) return "has a non-finite translation";
  if (!(t->scale > 0) || !std::isfinite(t->scale)) return "has a scale that is not a positive number";
  const auto& r = t->rotation;
  const double det = r[0][0] * (r[1][1] * r[2][2] - r[1][2] * r[2][1]) -
                     r[0][1] * (r[1][0] * r[2][2] - r[1][2] * r[2][0]) +
                     r[0][2] * (r[1][0] * r[2][1] - r[1][1] * r[2][0]);
  if (std::abs(det - 1) > 1e-6) return "has a rotation that is not proper (determinant " + std::to_string(det) + ")";
  return {};
}

}  // namespace

// What sample() shows: frames a and b (b null when held) blended by t.
struct Presenter::Choice {
  SampleResult result;
  std::shared_ptr<const Frame> a, b;
};

Presenter::Presenter(const PresentationOptions& options)
    : delay_(static_cast<std::int64_t>(std::llround(options.target_delay_ms * 1e6))) {
  stats_.delay_ms = static_cast<double>(delay_.delay_ns()) / 1e6;
}

void Presenter::add(std::shared_ptr<const Frame> frame, std::int64_t arrival_ns) {
  if (!frame) return;
  normals_.added(frame);  // before a sample can pick the frame, and outside the lock samples take
  const std::lock_guard lock(mutex_);
  const bool same_generation = !history_.empty() && history_.newest()->generation == frame->generation;
  const std::int64_t previous_ns = same_generation ? history_.newest()->depicts_time_ns : 0;
  if (!history_.add(frame)) return;
  if (same_generation) {
    if (latest_wanted_ns_ > previous_ns) ++stats_.late_frames;
    delay_.observe(arrival_ns - frame->depicts_time_ns, frame->depicts_time_ns - previous_ns);
  } else {
    latest_wanted_ns_ = std::numeric_limits<std::int64_t>::min();
    delay_.observe(arrival_ns - frame->depicts_time_ns, 0);
  }
  stats_.delay_ms = static_cast<double>(delay_.delay_ns()) / 1e6;
}

Presenter::Choice Presenter::choose(std::int64_t t, std::int64_t delay_ns) {
  const FrameHistory::Bracket br = history_.bracket(t);
  Choice c;
  SampleResult& r = c.result;
  r.delay_ns = delay_ns;
  r.frames_behind = br.frames_behind;
  const auto hold = [&](const std::shared_ptr<const Frame>& f) {
    c.a = f;
    r.mode = SampleMode::held;
    r.stream_time_ns = f->depicts_time_ns;
    r.seq_before = r.seq_after = f->seq;
    r.volume_ml = f->volume_ml;
  };
  const auto blend = [&](const std::shared_ptr<const Frame>& a, const std::shared_ptr<const Frame>& b,
                         SampleMode mode) {
    c.a = a;
    c.b = b;
    r.mode = mode;
    r.fraction = static_cast<double>(t - a->depicts_time_ns) /
                 static_cast<double>(b->depicts_time_ns - a->depicts_time_ns);
    r.stream_time_ns = t;
    r.seq_before = a->seq;
    r.seq_after = b->seq;
    r.volume_ml = lerp(a->volume_ml, b->volume_ml, r.fraction);
  };
  if (br.before && br.after) {
    blend(br.before, br.after, SampleMode::interpolated);
  } else if (br.after) {
    hold(br.after);  // before the oldest kept
  } else {
    const std::int64_t ahead = t - br.before->depicts_time_ns;
    if (ahead == 0) {
      hold(br.before);
      r.mode = SampleMode::interpolated;  // exactly on a frame
    } else if (br.before_newest && ahead <= br.newest_interval_ns) {
      blend(br.before_newest, br.before, SampleMode::extrapolated);
      r.extrapolated_ns = ahead;
    } else {
      hold(br.before);
    }
  }
  r.stream = c.a->stream;
  r.vertex_count = c.a->positions_mm.size() / 3;
  return c;
}

Result<SampleResult> Presenter::sample(std::int64_t display_ns, const SampleTarget& target) {
  Choice c;
  {
    const std::lock_guard lock(mutex_);
    if (history_.empty()) {
      ++stats_.refused_samples;
      return Error{ErrorCode::no_data, "sample: no frame yet"};
    }
    const std::int64_t delay_ns = delay_.delay_ns();
    c = choose(display_ns - delay_ns, delay_ns);
    const std::size_t floats = 3 * c.result.vertex_count;
    if (!target.positions || target.position_capacity < floats) {
      ++stats_.refused_samples;
      return too_small("positions", target.positions ? target.position_capacity : 0, floats);
    }
    if (target.normals && target.normal_capacity < floats) {
      ++stats_.refused_samples;
      return too_small("normals", target.normal_capacity, floats);
    }
    if (const std::string why = check_registration(target.model_to_world); !why.empty()) {
      ++stats_.refused_samples;
      return Error{ErrorCode::invalid_argument, "sample: model_to_world " + why};
    }
    if (target.normals && !c.result.stream) {
      ++stats_.refused_samples;
      return Error{ErrorCode::invalid_argument, "sample: normals need the frame's topology"};
    }
    latest_wanted_ns_ = std::max(latest_wanted_ns_, display_ns - delay_ns);
    ++stats_.samples;
    switch (c.result.mode) {
      case SampleMode::interpolated: ++stats_.interpolated; break;
      case SampleMode::extrapolated:
        ++stats_.extrapolated;
        stats_.extrapolated_ns += c.result.extrapolated_ns;
        break;
      case SampleMode::held: ++stats_.held; break;
    }
  }
  const VertexTransform transform = output_transform(target.convention, target.model_to_world);
  blend_transform(c.a->positions_mm.data(), c.b ? c.b->positions_mm.data() : nullptr,
                  static_cast<float>(c.result.fraction), c.result.vertex_count, transform, target.positions);
  if (target.normals) write_normals(c, target, transform);
  return std::move(c.result);
}

// Each frame's normals in the stream's frame, blended and turned like the
// positions: the transform is a rotation with a uniform scale, or a mirror
// whose triangles are wound the other way, so its linear part maps normals.
void Presenter::write_normals(const Choice& c, const SampleTarget& target, const VertexTransform& transform) {
  const FrameNormals::Normals a = normals_.of(c.a);
  const FrameNormals::Normals b = c.b ? normals_.of(c.b) : nullptr;
  blend_normals(a->data(), b ? b->data() : nullptr, static_cast<float>(c.result.fraction), c.result.vertex_count,
                transform, target.normals);
}

PresentationStats Presenter::stats() const {
  const std::lock_guard lock(mutex_);
  return stats_;
}

const char* to_string(SampleMode mode) {
  switch (mode) {
    case SampleMode::interpolated: return "interpolated";
    case SampleMode::extrapolated: return "extrapolated";
    case SampleMode::held: return "held";
  }
  return "unknown";
}

}  // namespace lungstream::sdk
