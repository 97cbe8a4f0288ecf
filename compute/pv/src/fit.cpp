// Fitting patient constants to measurements. FRC and TV enter the model
// linearly and are solved exactly for every candidate; the shape parameters
// (weights, timing) are searched with Nelder-Mead, N over a grid.
#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>
#include <numeric>

#include "lungstream/pv/pv.h"
#include "nelder_mead.h"
#include "trace_breaths.h"

namespace lungstream::pv {
namespace {

constexpr std::size_t kMinSamples = 20;
constexpr std::size_t kMaxSamples = 1'000'000;
// The search runs on at most this many evenly spaced samples; the reported
// residual always uses all of them.
constexpr std::size_t kSearchSamples = 20'000;
constexpr double kReferenceFrc = 1000.0;  // the unit-tidal model runs from here

Status check_columns(const std::vector<double>& a, const std::vector<double>& b, const char* what) {
  if (a.size() != b.size())
    return invalid_argument(std::string(what) + ": columns have different lengths");
  if (a.size() < kMinSamples)
    return invalid_argument(std::string(what) + ": need at least 20 samples, got " +
                            std::to_string(a.size()));
  if (a.size() > kMaxSamples)
    return invalid_argument(std::string(what) + ": more than a million samples");
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (!std::isfinite(a[i]) || !std::isfinite(b[i]))
      return invalid_argument(std::string(what) + ": sample " + std::to_string(i + 1) +
                              " is not a finite number");
  }
  return Ok{};
}

// Least squares of y = offset + scale * u, closed form.
struct LinearFit {
  double offset = 0.0, scale = 0.0, sum_squares = std::numeric_limits<double>::infinity();
};
LinearFit fit_line(const std::vector<double>& u, const std::vector<double>& y) {
  const double n = static_cast<double>(u.size());
  double su = 0, sy = 0, suu = 0, suy = 0;
  for (std::size_t i = 0; i < u.size(); ++i) {
    su += u[i], sy += y[i], suu += u[i] * u[i], suy += u[i] * y[i];
  }
  const double det = n * suu - su * su;
  LinearFit fit;
  if (det <= 1e-12 * n * n) return fit;
  fit.scale = (n * suy - su * sy) / det;
  fit.offset = (sy - fit.scale * su) / n;
  fit.sum_squares = 0.0;
  for (std::size_t i = 0; i < u.size(); ++i) {
    const double r = y[i] - fit.offset - fit.scale * u[i];
    fit.sum_squares += r * r;
  }
  return fit;
}

std::vector<double> every_nth(const std::vector<double>& v) {
  const std::size_t stride = (v.size() + kSearchSamples - 1) / kSearchSamples;
  std::vector<double> out;
  for (std::size_t i = 0; i < v.size(); i += stride) out.push_back(v[i]);
  return out;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t m = v.size() / 2;
  return v.size() % 2 ? v[m] : 0.5 * (v[m - 1] + v[m]);
}

// First guesses of the timing, from where the trace rises through its middle.
struct TimingGuess {
  double period_s = 0, inspiratory_fraction = 0, start_s = 0;
};
TimingGuess guess_timing(const std::vector<double>& t, const detail::TraceBreaths& breaths) {
  const std::vector<std::size_t>& rises = breaths.rises;
  const std::vector<double>& smooth = breaths.smooth;
  std::vector<double> periods;
  for (std::size_t k = 1; k < rises.size(); ++k) periods.push_back(t[rises[k]] - t[rises[k - 1]]);
  TimingGuess guess;
  guess.period_s = median(periods);
  std::vector<double> inspirations;
  for (std::size_t k = 1; k < rises.size(); ++k) {
    // The trough before this rise starts the breath; the peak after it ends inspiration.
    const auto trough =
        std::min_element(smooth.begin() + long(rises[k - 1]), smooth.begin() + long(rises[k]));
    const auto peak_end = k + 1 < rises.size() ? smooth.begin() + long(rises[k + 1]) : smooth.end();
    const auto peak = std::max_element(smooth.begin() + long(rises[k]), peak_end);
    const double ti =
        t[std::size_t(peak - smooth.begin())] - t[std::size_t(trough - smooth.begin())];
    if (ti > 0.0 && ti < guess.period_s) inspirations.push_back(ti);
    if (k == 1) guess.start_s = t[std::size_t(trough - smooth.begin())];
  }
  const double ti = inspirations.empty() ? guess.period_s / 3.0 : median(inspirations);
  guess.inspiratory_fraction = std::clamp(ti / guess.period_s, 0.1, 0.9);
  return guess;
}

// The N values tried: the initial one and a spread around it.
std::vector<int> candidate_steps(int initial) {
  std::vector<int> steps{initial};
  for (double factor : {0.3, 0.45, 0.65, 0.8, 1.25, 1.6, 2.2})
    steps.push_back(std::clamp(int(std::lround(initial * factor)), 8, 2000));
  std::sort(steps.begin(), steps.end());
  steps.erase(std::unique(steps.begin(), steps.end()), steps.end());
  return steps;
}

// The best shape over N (a grid, then halving strides around the winner) and,
// for each N tried, the continuous parameters by Nelder-Mead.
using Cost = std::function<double(const std::vector<double>&)>;
struct ShapeFit {
  int steps = 0;
  std::vector<double> point;
  double cost = std::numeric_limits<double>::infinity();
};
ShapeFit search_shape(const std::function<Cost(int)>& cost_for, const std::vector<double>& start,
                      const std::vector<double>& edges, int initial_steps) {
  ShapeFit best{initial_steps, start};
  auto consider = [&](int steps, const std::vector<double>& from, int evaluations) {
    if (steps < 2) return;
    const auto found = detail::nelder_mead(cost_for(steps), from, edges, evaluations);
    if (found.value < best.cost) best = {steps, found.point, found.value};
  };
  for (int steps : candidate_steps(initial_steps)) consider(steps, start, 500);
  if (!std::isfinite(best.cost)) return best;
  for (int stride = std::max(1, best.steps / 8); stride >= 1; stride /= 2) {
    const ShapeFit centre = best;
    consider(centre.steps - stride, centre.point, 400);
    consider(centre.steps + stride, centre.point, 400);
  }
  consider(best.steps, best.point, 800);
  return best;
}

PvParameters unit_model(const PvParameters& initial, int steps, const double* weights) {
  PvParameters pv = initial;
  pv.frc_ml = kReferenceFrc;
  pv.tidal_ml = 1.0;
  pv.steps = steps;
  for (std::size_t i = 0; i < pv.weights.size(); ++i) pv.weights[i] = weights[i];
  return pv;
}

// PV samples carry no timing: their curves assume the default pattern and
// mechanics, as the resistance below does.
Result<PvCurves> untimed_curves(const PvParameters& pv) {
  Patient patient;
  patient.pv = pv;
  return generate_curves(patient);
}

void finish(FitResult& result, double sum_squares, std::size_t samples) {
  result.samples = static_cast<int>(samples);
  result.rms_ml = std::sqrt(sum_squares / double(samples));
  result.rms_percent_tv = 100.0 * result.rms_ml / result.patient.pv.tidal_ml;
}

// The model breath with unit tidal volume above 0 for a pattern, sampled at
// `times` less `start_s`. False when the pattern or shape is not valid.
bool unit_breath(const PvParameters& shape, double breaths_per_min, double inspiratory_fraction,
                 double start_s, const std::vector<double>& times, std::vector<double>& u) {
  Patient patient;
  patient.pv = shape;
  patient.pattern.breaths_per_min = breaths_per_min;
  patient.pattern.inspiratory_ratio = inspiratory_fraction;
  patient.pattern.expiratory_ratio = 1.0 - inspiratory_fraction;
  auto timeline = BreathingTimeline::create(patient);
  if (!timeline) return false;
  u.resize(times.size());
  for (std::size_t i = 0; i < times.size(); ++i)
    u[i] = timeline->sample(times[i] - start_s).volume_ml - kReferenceFrc;
  return true;
}

// A fit's patient, its model value at every sample and, for per-breath fits,
// the model tidal volume of each whole breath.
struct TraceFit {
  FitResult result;
  std::vector<double> fitted, breath_tidal_ml;
};

Result<TraceFit> fit_periodic(const std::vector<double>& time_s,
                              const std::vector<double>& volume_ml, const PvParameters& initial,
                              const TimingGuess& guess) {
  const std::size_t levels = initial.weights.size();
  // point = [period, inspiratory fraction, start time, weights...]; the model
  // shape u runs from 0 to 1 and the line v = FRC + TV u is solved exactly.
  auto model_shape = [&](int steps, const std::vector<double>& point,
                         const std::vector<double>& times, std::vector<double>& u) {
    if (point[0] <= 0.0 || point[1] < 0.05 || point[1] > 0.95) return false;
    return unit_breath(unit_model(initial, steps, point.data() + 3), 60.0 / point[0], point[1],
                       point[2], times, u);
  };
  const std::vector<double> search_t = every_nth(time_s), search_v = every_nth(volume_ml);
  std::vector<double> u;
  auto cost_for = [&](int steps) {
    return [&, steps](const std::vector<double>& point) -> double {
      if (!model_shape(steps, point, search_t, u)) return std::numeric_limits<double>::infinity();
      const LinearFit line = fit_line(u, search_v);
      return line.scale > 0.0 ? line.sum_squares : std::numeric_limits<double>::infinity();
    };
  };
  std::vector<double> start{guess.period_s, guess.inspiratory_fraction, guess.start_s};
  start.insert(start.end(), initial.weights.begin(), initial.weights.end());
  std::vector<double> edges{0.03 * guess.period_s, 0.04, 0.03 * guess.period_s};
  edges.insert(edges.end(), levels, 0.05);
  const ShapeFit shape = search_shape(cost_for, start, edges, initial.steps);
  if (!std::isfinite(shape.cost))
    return invalid_argument("volume trace: no periodic breath of the model fits this trace");
  const std::vector<double>& best = shape.point;

  // FRC, TV and the residual of the winner, over every sample.
  model_shape(shape.steps, best, time_s, u);
  const LinearFit line = fit_line(u, volume_ml);
  TraceFit fit;
  fit.result.patient.pv = unit_model(initial, shape.steps, best.data() + 3);
  fit.result.patient.pv.frc_ml = line.offset;
  fit.result.patient.pv.tidal_ml = line.scale;
  fit.result.patient.pattern.breaths_per_min = 60.0 / best[0];
  fit.result.patient.pattern.inspiratory_ratio = 1.0;
  fit.result.patient.pattern.expiratory_ratio = (1.0 - best[1]) / best[1];
  fit.result.has_timing = true;
  finish(fit.result, line.sum_squares, time_s.size());
  for (double x : u) fit.fitted.push_back(line.offset + line.scale * x);
  return fit;
}

// Each whole breath on its own measured timing, with its own FRC and TV
// solved exactly; the weights and N are shared and searched.
Result<TraceFit> fit_per_breath(const std::vector<double>& time_s,
                                const std::vector<double>& volume_ml, const PvParameters& initial,
                                const detail::TraceBreaths& breaths) {
  struct Breath {
    std::size_t from, to;
    double start_s, inspiratory_s, duration_s;
    std::vector<double> times, volumes;  // every search stride-th sample of the breath
  };
  const std::size_t stride = (volume_ml.size() + kSearchSamples - 1) / kSearchSamples;
  std::vector<Breath> all;
  for (std::size_t k = 0; k < breaths.whole(); ++k) {
    Breath b{breaths.starts[k],
             breaths.starts[k + 1],
             time_s[breaths.starts[k]],
             time_s[breaths.peaks[k]] - time_s[breaths.starts[k]],
             time_s[breaths.starts[k + 1]] - time_s[breaths.starts[k]],
             {},
             {}};
    for (std::size_t i = b.from; i < b.to; i += stride)
      b.times.push_back(time_s[i]), b.volumes.push_back(volume_ml[i]);
    all.push_back(std::move(b));
  }
  // One breath's line v = FRC + TV u over `times`; infinite when it does not fit.
  std::vector<double> u;
  auto breath_line = [&](const PvParameters& shape, const Breath& b,
                         const std::vector<double>& times, const std::vector<double>& volumes) {
    if (!(b.inspiratory_s > 0.0 && b.inspiratory_s < b.duration_s) ||
        !unit_breath(shape, 60.0 / b.duration_s, b.inspiratory_s / b.duration_s, b.start_s, times,
                     u))
      return LinearFit{};
    return fit_line(u, volumes);
  };
  // The trace's marks put each breath's start and end of inspiration within a
  // sample or two; a search per breath on the initial shape settles them.
  const PvParameters initial_shape = unit_model(initial, initial.steps, initial.weights.data());
  for (Breath& b : all) {
    const double end_s = b.start_s + b.duration_s;
    auto timing_cost = [&](const std::vector<double>& x) {
      Breath moved = b;
      moved.start_s = x[0];
      moved.inspiratory_s = x[1];
      moved.duration_s = end_s - x[0];
      const LinearFit line = breath_line(initial_shape, moved, b.times, b.volumes);
      return line.scale > 0.0 ? line.sum_squares : std::numeric_limits<double>::infinity();
    };
    const auto found =
        detail::nelder_mead(timing_cost, {b.start_s, b.inspiratory_s}, {0.02, 0.02}, 200);
    if (std::isfinite(found.value)) {
      b.start_s = found.point[0];
      b.inspiratory_s = found.point[1];
      b.duration_s = end_s - found.point[0];
    }
  }
  auto cost_for = [&](int steps) {
    return [&, steps](const std::vector<double>& weights) -> double {
      const PvParameters shape = unit_model(initial, steps, weights.data());
      double total = 0.0;
      for (const Breath& b : all) {
        const LinearFit line = breath_line(shape, b, b.times, b.volumes);
        if (!(line.scale > 0.0)) return std::numeric_limits<double>::infinity();
        total += line.sum_squares;
      }
      return total;
    };
  };
  const std::vector<double> edges(initial.weights.size(), 0.05);
  const ShapeFit shape = search_shape(cost_for, initial.weights, edges, initial.steps);
  if (!std::isfinite(shape.cost))
    return invalid_argument("volume trace: no breath-by-breath fit of the model fits this trace");

  TraceFit fit;
  const PvParameters best = unit_model(initial, shape.steps, shape.point.data());
  fit.fitted.assign(volume_ml.size(), std::numeric_limits<double>::quiet_NaN());
  std::vector<double> frc, tidal, duration, expiratory_ratio;
  double sum_squares = 0.0;
  for (const Breath& b : all) {
    const std::vector<double> times(time_s.begin() + long(b.from), time_s.begin() + long(b.to));
    const std::vector<double> volumes(volume_ml.begin() + long(b.from),
                                      volume_ml.begin() + long(b.to));
    const LinearFit line = breath_line(best, b, times, volumes);
    for (std::size_t i = 0; i < u.size(); ++i)
      fit.fitted[b.from + i] = line.offset + line.scale * u[i];
    sum_squares += line.sum_squares;
    frc.push_back(line.offset);
    tidal.push_back(line.scale);
    duration.push_back(b.duration_s);
    expiratory_ratio.push_back((b.duration_s - b.inspiratory_s) / b.inspiratory_s);
  }
  fit.result.mode = FitMode::per_breath;
  fit.breath_tidal_ml = tidal;
  fit.result.patient.pv = best;
  fit.result.patient.pv.frc_ml = median(frc);
  fit.result.patient.pv.tidal_ml = median(tidal);
  fit.result.patient.pattern.breaths_per_min = 60.0 / median(duration);
  fit.result.patient.pattern.inspiratory_ratio = 1.0;
  fit.result.patient.pattern.expiratory_ratio = median(expiratory_ratio);
  fit.result.has_timing = true;
  finish(fit.result, sum_squares, all.back().to - all.front().from);
  return fit;
}

// Sum of squared residuals of `fitted` over samples [from, to).
double sum_squares(const std::vector<double>& fitted, const std::vector<double>& volume_ml,
                   std::size_t from, std::size_t to) {
  double total = 0.0;
  for (std::size_t i = from; i < to; ++i)
    total += (volume_ml[i] - fitted[i]) * (volume_ml[i] - fitted[i]);
  return total;
}

std::vector<BreathStatistics> breath_statistics(const std::vector<double>& time_s,
                                                const std::vector<double>& volume_ml,
                                                const detail::TraceBreaths& breaths,
                                                const TraceFit& fit) {
  const std::vector<double>& fitted = fit.fitted;
  std::vector<BreathStatistics> out;
  for (std::size_t k = 0; k < breaths.whole(); ++k) {
    const std::size_t from = breaths.starts[k], to = breaths.starts[k + 1], peak = breaths.peaks[k];
    BreathStatistics s;
    s.start_s = time_s[from];
    s.duration_s = time_s[to] - time_s[from];
    s.inspiratory_s = time_s[peak] - time_s[from];
    // The model's tidal volume for this breath, scaled to the breath by least
    // squares: noise, the sampling and the smoothing that finds the breath do
    // not bias it.
    const std::vector<double> model(fitted.begin() + long(from), fitted.begin() + long(to));
    const std::vector<double> measured(volume_ml.begin() + long(from),
                                       volume_ml.begin() + long(to));
    const double model_tidal_ml =
        fit.breath_tidal_ml.empty() ? fit.result.patient.pv.tidal_ml : fit.breath_tidal_ml[k];
    s.tidal_ml = fit_line(model, measured).scale * model_tidal_ml;
    s.rms_ml = std::sqrt(sum_squares(fitted, volume_ml, from, to) / double(to - from));
    out.push_back(s);
  }
  return out;
}

}  // namespace

Result<FitResult> fit_volume_trace(const std::vector<double>& time_s,
                                   const std::vector<double>& volume_ml,
                                   const PvParameters& initial) {
  if (auto status = check_columns(time_s, volume_ml, "volume trace"); !status)
    return status.error();
  for (std::size_t i = 1; i < time_s.size(); ++i) {
    if (!(time_s[i] > time_s[i - 1]))
      return invalid_argument("volume trace: time_s must increase, but row " +
                              std::to_string(i + 1) + " does not");
  }
  if (auto status = validate(initial); !status) return status.error();
  auto breaths = detail::find_breaths(time_s, volume_ml);
  if (!breaths) return breaths.error();
  Result<TraceFit> chosen =
      fit_periodic(time_s, volume_ml, initial, guess_timing(time_s, *breaths));
  if (breaths->whole() >= 1) {
    auto per_breath = fit_per_breath(time_s, volume_ml, initial, *breaths);
    const std::size_t from = breaths->starts.front(), to = breaths->starts.back();
    if (!chosen && !per_breath)
      return invalid_argument(
          "volume trace: the model fits this trace neither as one periodic breath nor breath by "
          "breath");
    if (per_breath && (!chosen || sum_squares(per_breath->fitted, volume_ml, from, to) <
                                      sum_squares(chosen->fitted, volume_ml, from, to)))
      chosen = std::move(per_breath);
  }
  if (!chosen) return chosen.error();
  std::vector<BreathStatistics> statistics =
      breath_statistics(time_s, volume_ml, *breaths, *chosen);
  FitResult best = std::move(chosen->result);
  best.breaths = std::move(statistics);
  if (auto status = validate(best.patient.pv); !status)
    return invalid_argument("volume trace: the best fit is not a valid patient (" +
                            status.error().message + ")");
  return best;
}

namespace {

// Position along a monotone phase path where its normalised volume equals y.
struct PathPoint {
  double velocity_per_step;
};
PathPoint locate(const PhasePath& path, double y) {
  const auto& v = path.volume_ml;
  const bool rising = v.back() > v.front();
  std::size_t lo = 0, hi = v.size() - 1;
  const double target = kReferenceFrc + y;
  while (hi - lo > 1) {
    const std::size_t mid = (lo + hi) / 2;
    ((v[mid] < target) == rising ? lo : hi) = mid;
  }
  const double span = v[hi] - v[lo];
  const double f = span != 0.0 ? std::clamp((target - v[lo]) / span, 0.0, 1.0) : 0.0;
  return {path.velocity_ml[lo] + f * (path.velocity_ml[hi] - path.velocity_ml[lo])};
}

}  // namespace

Result<FitResult> fit_pv_samples(const std::vector<double>& pressure_cmh2o,
                                 const std::vector<double>& volume_ml,
                                 const PvParameters& initial) {
  if (auto status = check_columns(pressure_cmh2o, volume_ml, "PV samples"); !status)
    return status.error();
  if (auto status = validate(initial); !status) return status.error();
  const double frc = *std::min_element(volume_ml.begin(), volume_ml.end());
  const double tidal = *std::max_element(volume_ml.begin(), volume_ml.end()) - frc;
  if (!(tidal > 0.0)) return invalid_argument("PV samples: the volume never changes");
  const std::size_t n = volume_ml.size();
  std::vector<bool> inflating(n);
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t a = i > 0 ? i - 1 : 0, b = std::min(n - 1, i + 1);
    inflating[i] = volume_ml[b] > volume_ml[a];
  }
  if (std::count(inflating.begin(), inflating.end(), true) < 3 ||
      std::count(inflating.begin(), inflating.end(), false) < 3)
    return invalid_argument("PV samples: need both an inflation and a deflation limb");

  // For a shape, pressure = a (V - FRC) + b w + c, with w the model's velocity
  // at V: linear in a = 1/C, b = R times the step rate and c = PEEP. Each limb
  // has its own b because inhalation and exhalation last different times.
  struct Mechanics {
    Eigen::Vector4d coefficients;
    double sum_squares;
  };
  // The search solves on every stride-th sample; the final answer on all.
  auto solve_mechanics = [&](const PvCurves& curves, std::size_t stride) -> Mechanics {
    const std::size_t rows = (n + stride - 1) / stride;
    Eigen::MatrixXd design = Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(rows), 4);
    Eigen::VectorXd target(static_cast<Eigen::Index>(rows));
    for (std::size_t i = 0; i < n; i += stride) {
      const double y = (volume_ml[i] - frc) / tidal;
      const PhasePath& limb = inflating[i] ? curves.inhale : curves.exhale;
      const auto row = static_cast<Eigen::Index>(i / stride);
      design(row, 0) = volume_ml[i] - frc;
      design(row, inflating[i] ? 1 : 2) = locate(limb, y).velocity_per_step * tidal;
      design(row, 3) = 1.0;
      target(row) = pressure_cmh2o[i];
    }
    const Eigen::Vector4d x = design.colPivHouseholderQr().solve(target);
    return {x, (design * x - target).squaredNorm()};
  };
  const std::size_t search_stride = (n + kSearchSamples - 1) / kSearchSamples;
  auto cost_for = [&](int steps) {
    return [&, steps](const std::vector<double>& weights) -> double {
      auto curves = untimed_curves(unit_model(initial, steps, weights.data()));
      if (!curves) return std::numeric_limits<double>::infinity();
      const Mechanics m = solve_mechanics(*curves, search_stride);
      return m.coefficients[0] > 0.0 ? m.sum_squares : std::numeric_limits<double>::infinity();
    };
  };
  const std::vector<double> edges(initial.weights.size(), 0.05);
  const ShapeFit shape = search_shape(cost_for, initial.weights, edges, initial.steps);
  if (!std::isfinite(shape.cost))
    return invalid_argument("PV samples: no model fits these samples");
  const int best_steps = shape.steps;
  const std::vector<double>& best_weights = shape.point;

  FitResult best;
  best.patient.pv = unit_model(initial, best_steps, best_weights.data());
  best.patient.pv.frc_ml = frc;
  best.patient.pv.tidal_ml = tidal;
  // The mechanics are solved on the unit model, where the limbs are searched.
  const Mechanics m =
      solve_mechanics(*untimed_curves(unit_model(initial, best_steps, best_weights.data())), 1);
  const double compliance = 1.0 / m.coefficients[0];
  best.patient.mechanics.compliance_ml_per_cmh2o = compliance;
  // b = R (L/ml) / step duration; the step duration assumes the initial pattern.
  const double step_s = best.patient.pattern.inspiratory_s() / best_steps;
  best.patient.mechanics.resistance_cmh2o_s_per_l =
      std::max(0.0, m.coefficients[1] * step_s * 1000.0);
  best.patient.mechanics.peep_cmh2o = m.coefficients[3];
  best.has_timing = false;
  // The residual is in pressure; C turns it into the volume error it stands for.
  finish(best, m.sum_squares * compliance * compliance, n);
  return best;
}

}  // namespace lungstream::pv
