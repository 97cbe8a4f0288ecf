// The model carrying on where a live breathing signal stopped: a PV timeline
// of the last estimated breathing (tidal volume, rate, I:E over the given
// patient's FRC and PV constants), entered at the point of its breath whose
// phase is the signal's and whose volume is nearest the signal's last one,
// plus the remaining difference, which fades out over one breath. So the lung
// goes on breathing as it did, without a jump.
//
// Contract: start returns the timeline's Error for estimates it cannot
// breathe (the caller falls back on the patient as given). Allocates the
// timeline's curves.
#pragma once

#include <cstdint>
#include <optional>

#include "lungstream/pv/breath_tracker.h"
#include "lungstream/pv/pv.h"

namespace lungstream::server {

class ModelContinuation {
 public:
  // `last` is the signal's last depicted breathing (volume in the PV's
  // terms: FRC + the volume above end-expiration) at start_s (any clock in
  // seconds, the one sample() is asked on).
  static Result<ModelContinuation> start(const pv::Patient& patient,
                                         const pv::BreathEstimates& estimates,
                                         const pv::BreathingSample& last, double start_s);
  pv::BreathingSample sample(double time_s) const;
  const pv::Patient& patient() const { return timeline_.patient(); }

 private:
  ModelContinuation(pv::BreathingTimeline timeline, double start_s, double entry_s,
                    double offset_ml);
  pv::BreathingTimeline timeline_;
  double start_s_, entry_s_;  // timeline time entry_s_ at start_s_
  double offset_ml_;          // faded out over one period
};

// The patient of the estimates: their tidal volume, rate and I:E where they
// have any breath, the rest from `patient`.
pv::Patient estimated_patient(const pv::Patient& patient, const pv::BreathEstimates& estimates);

}  // namespace lungstream::server
