#include "breath_sample_check.h"

#include <cmath>

namespace lungstream::server {
namespace {

bool finite_or_absent(const std::optional<double>& v) { return !v || std::isfinite(*v); }
bool within(const std::optional<double>& v, double bound) { return !v || std::abs(*v) <= bound; }

}  // namespace

SampleVerdict SampleCheck::judge(const pv::BreathSample& s) const {
  if (!std::isfinite(s.time_s) || !finite_or_absent(s.flow_ml_s) ||
      !finite_or_absent(s.volume_ml) || !finite_or_absent(s.pressure_cmh2o))
    return SampleVerdict::not_finite;
  if (!s.flow_ml_s && !s.volume_ml) return SampleVerdict::empty;  // pressure alone cannot drive
  if (!within(s.time_s, limits_.max_abs_time_s) ||
      !within(s.flow_ml_s, limits_.max_abs_flow_ml_s) ||
      !within(s.volume_ml, limits_.max_abs_volume_ml) ||
      !within(s.pressure_cmh2o, limits_.max_abs_pressure_cmh2o))
    return SampleVerdict::out_of_range;
  if (last_time_s_ && s.time_s == *last_time_s_) return SampleVerdict::duplicate;
  if (last_time_s_ && s.time_s < *last_time_s_) return SampleVerdict::backwards;
  return SampleVerdict::accepted;
}

SampleVerdict SampleCheck::check(const pv::BreathSample& sample) {
  const SampleVerdict verdict = judge(sample);
  switch (verdict) {
    case SampleVerdict::accepted:
      last_time_s_ = sample.time_s;
      break;
    case SampleVerdict::not_finite:
      ++rejections_.not_finite;
      break;
    case SampleVerdict::out_of_range:
      ++rejections_.out_of_range;
      break;
    case SampleVerdict::empty:
      ++rejections_.empty;
      break;
    case SampleVerdict::backwards:
      ++rejections_.backwards;
      break;
    case SampleVerdict::duplicate:
      ++rejections_.duplicate;
      break;
  }
  return verdict;
}

}  // namespace lungstream::server
