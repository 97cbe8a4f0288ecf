#include "model_continuation.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace lungstream::server {
namespace {

// Points of a breath tried when entering the timeline.
constexpr int kEntryPoints = 512;

}  // namespace

pv::Patient estimated_patient(const pv::Patient& patient, const pv::BreathEstimates& e) {
  pv::Patient out = patient;
  if (e.breaths == 0) return out;
  if (std::isfinite(e.tidal_ml) && e.tidal_ml > 0) out.pv.tidal_ml = e.tidal_ml;
  if (std::isfinite(e.breaths_per_min) && e.breaths_per_min > 0)
    out.pattern.breaths_per_min = e.breaths_per_min;
  if (std::isfinite(e.ie_ratio) && e.ie_ratio > 0) {
    out.pattern.inspiratory_ratio = 1.0;
    out.pattern.expiratory_ratio = e.ie_ratio;
  }
  return out;
}

ModelContinuation::ModelContinuation(pv::BreathingTimeline timeline, double start_s,
                                     double entry_s, double offset_ml)
    : timeline_(std::move(timeline)), start_s_(start_s), entry_s_(entry_s), offset_ml_(offset_ml) {}

Result<ModelContinuation> ModelContinuation::start(const pv::Patient& patient,
                                                   const pv::BreathEstimates& estimates,
                                                   const pv::BreathingSample& last,
                                                   double start_s) {
  auto timeline = pv::BreathingTimeline::create(estimated_patient(patient, estimates));
  if (!timeline) return timeline.error();
  const double period = timeline->patient().pattern.period_s();
  double entry_s = 0.0, best = std::numeric_limits<double>::infinity();
  for (int i = 0; i < kEntryPoints; ++i) {
    const double t = period * i / kEntryPoints;
    const pv::BreathingSample s = timeline->sample(t);
    const double distance = std::abs(s.volume_ml - last.volume_ml) +
                            (s.phase == last.phase ? 0.0 : 1e9);  // the same phase first
    if (distance < best) {
      best = distance;
      entry_s = t;
    }
  }
  const double offset = last.volume_ml - timeline->sample(entry_s).volume_ml;
  return ModelContinuation(std::move(timeline).value(), start_s, entry_s, offset);
}

pv::BreathingSample ModelContinuation::sample(double time_s) const {
  const double since = std::max(0.0, time_s - start_s_);
  pv::BreathingSample s = timeline_.sample(entry_s_ + since);
  const double period = timeline_.patient().pattern.period_s();
  s.volume_ml += offset_ml_ * std::max(0.0, 1.0 - since / period);
  return s;
}

}  // namespace lungstream::server
