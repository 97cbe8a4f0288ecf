// Synthetic breathing traces for the tracker's tests: physiological breaths
// (a half-cosine inhalation, a passive exponential exhalation, optional
// pauses), each with its own timing and depth, measured as flow with a leak
// or as volume with drift, with noise, irregular sample spacing and gaps.
#pragma once

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>
#include <utility>
#include <vector>

#include "lungstream/pv/breath_trace.h"

namespace lungstream::pv::testing {

struct SyntheticBreath {
  double tidal_ml = 500.0;
  double inhale_s = 4.0 / 3.0;  // 15/min, I:E 1:2
  double exhale_s = 8.0 / 3.0;  // passive, down to end_ml
  double end_inspiratory_pause_s = 0.0;
  double end_expiratory_pause_s = 0.0;
  double end_ml = 0.0;  // where the exhalation ends (0: the FRC); the next breath starts there
};

struct TraceOptions {
  bool flow = true;  // flow_ml_s, else volume_ml
  double rate_hz = 100.0;
  double spacing_jitter = 0.0;   // each interval is 1/rate_hz times 1 +- this (uniform)
  double leak_ml_s = 0.0;        // added to the flow: what does not come back
  double leak_swing_ml_s = 0.0;  // the leak also swings by this over a minute
  // White noise on each sample as a sensor at 100 Hz has it; a sensor at
  // another rate averages over its own interval, so its noise scales with
  // the square root of the rate.
  double flow_noise_ml_s = 0.0;
  double volume_noise_ml = 0.0;
  double volume_drift_ml_s = 0.0;               // added to the volume, as a drifting spirometer
  std::vector<std::pair<double, double>> gaps;  // [from, to): no samples there
  unsigned seed = 1;
};

// The breaths as they were made: times from the start of each inhalation.
struct MadeBreath {
  double start_s, inhale_s, exhale_s, tidal_ml;
};

struct SyntheticTrace {
  std::vector<BreathSample> samples;
  std::vector<MadeBreath> breaths;  // every breath the trace holds whole
};

// The first breath is a lead-in (the trace starts halfway through its
// exhalation) and an inhalation follows the last, so the trace holds
// breaths[1..] whole.
inline SyntheticTrace make_trace(const std::vector<SyntheticBreath>& breaths,
                                 const TraceOptions& options) {
  struct Piece {
    double start_s, from_ml;
    SyntheticBreath breath;
  };
  std::vector<Piece> pieces;
  double t = 0.0, level = 0.0;
  for (const auto& b : breaths) {
    pieces.push_back({t, level, b});
    t += b.inhale_s + b.end_inspiratory_pause_s + b.exhale_s + b.end_expiratory_pause_s;
    level = b.end_ml;
  }
  const SyntheticBreath& last = breaths.back();
  const double begin_s =
      breaths[0].inhale_s + breaths[0].end_inspiratory_pause_s + 0.5 * breaths[0].exhale_s;
  const double end_s = t + last.inhale_s;
  pieces.push_back({t, level, last});  // the closing inhalation

  // Volume above the FRC and its flow at time `at`.
  auto lung = [&](double at) -> std::pair<double, double> {
    std::size_t i = 0;
    while (i + 1 < pieces.size() && pieces[i + 1].start_s <= at) ++i;
    const Piece& p = pieces[i];
    const SyntheticBreath& b = p.breath;
    double s = at - p.start_s;
    const double peak = p.from_ml + b.tidal_ml;
    if (s < b.inhale_s) {
      const double x = std::numbers::pi * s / b.inhale_s;
      return {p.from_ml + b.tidal_ml * 0.5 * (1 - std::cos(x)),
              b.tidal_ml * 0.5 * std::numbers::pi / b.inhale_s * std::sin(x)};
    }
    s -= b.inhale_s;
    if (s < b.end_inspiratory_pause_s) return {peak, 0.0};
    s -= b.end_inspiratory_pause_s;
    if (s < b.exhale_s) {
      // Passive: exponential with tau a quarter of the exhalation, its flow
      // reaching its peak over the first ~0.2 s (u' rises from 0 to 1).
      const double tau = b.exhale_s / 4.0, onset = 0.1;
      auto u = [&](double x) { return x - onset * (1 - std::exp(-x / onset)); };
      const double tail = std::exp(-u(b.exhale_s) / tau);
      const double out = (peak - b.end_ml) / (1 - tail);
      const double decay = std::exp(-u(s) / tau);
      return {b.end_ml + out * (decay - tail), -out / tau * decay * (1 - std::exp(-s / onset))};
    }
    return {b.end_ml, 0.0};
  };

  SyntheticTrace trace;
  for (std::size_t i = 1; i + 1 < pieces.size(); ++i) {
    const SyntheticBreath& b = pieces[i].breath;
    trace.breaths.push_back({pieces[i].start_s, b.inhale_s + b.end_inspiratory_pause_s,
                             b.exhale_s + b.end_expiratory_pause_s, b.tidal_ml});
  }
  std::mt19937 random(options.seed);
  // A normal distribution needs a positive spread even where it is not drawn.
  const double noise_scale = std::sqrt(options.rate_hz / 100.0);
  std::normal_distribution<double> flow_noise(
      0.0, std::max(options.flow_noise_ml_s * noise_scale, 1e-9));
  std::normal_distribution<double> volume_noise(
      0.0, std::max(options.volume_noise_ml * noise_scale, 1e-9));
  std::uniform_real_distribution<double> jitter(-options.spacing_jitter, options.spacing_jitter);
  for (double at = begin_s; at < end_s; at += (1.0 + jitter(random)) / options.rate_hz) {
    bool in_gap = false;
    for (const auto& [from, to] : options.gaps) in_gap = in_gap || (at >= from && at < to);
    if (in_gap) continue;
    const auto [volume, flow] = lung(at);
    BreathSample sample;
    sample.time_s = at;
    if (options.flow) {
      const double leak =
          options.leak_ml_s + options.leak_swing_ml_s * std::sin(2 * std::numbers::pi * at / 60.0);
      sample.flow_ml_s = flow + leak + (options.flow_noise_ml_s > 0 ? flow_noise(random) : 0.0);
    } else {
      sample.volume_ml = 2400.0 + volume + options.volume_drift_ml_s * at +
                         (options.volume_noise_ml > 0 ? volume_noise(random) : 0.0);
    }
    trace.samples.push_back(sample);
  }
  return trace;
}

// `count` breaths whose rate, depth and I:E wander from breath to breath.
inline std::vector<SyntheticBreath> irregular_breaths(int count, unsigned seed) {
  std::mt19937 random(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::vector<SyntheticBreath> breaths;
  for (int i = 0; i < count; ++i) {
    SyntheticBreath b;
    const double period = 60.0 / (10.0 + 10.0 * unit(random));  // 10 to 20 per minute
    const double inspiratory_fraction = 0.3 + 0.15 * unit(random);
    b.tidal_ml = 350.0 + 300.0 * unit(random);
    b.inhale_s = period * inspiratory_fraction;
    b.exhale_s = period - b.inhale_s;
    breaths.push_back(b);
  }
  return breaths;
}

}  // namespace lungstream::pv::testing
