#include "curve_plots.h"

namespace lungstream::pv::cli {

Table curve_table(const PvCurves& curves) {
  Table table;
  table.columns = {"step", "inhale_ml", "exhale_ml", "inhale_damping", "exhale_damping"};
  for (int step = 0; step <= curves.steps(); ++step) {
    const auto i = static_cast<std::size_t>(step);
    // Volumes follow the paper's plot; damping is each phase's own, in time order.
    table.rows.push_back({double(step), curves.inhale.volume_ml[i], curves.exhale_plotted_ml(step),
                          curves.inhale.damping[i], curves.exhale.damping[i]});
  }
  return table;
}

void add_curve_series(Plot& plot, const PvCurves& curves, const std::string& label,
                      int color_index) {
  Series inhale{"Inhalation " + label, {}, {}, "lines lc " + std::to_string(color_index)};
  Series exhale{"Exhalation " + label, {}, {}, "lines dt 2 lc " + std::to_string(color_index)};
  for (int step = 0; step <= curves.steps(); ++step) {
    inhale.x.push_back(step);
    inhale.y.push_back(curves.inhale.volume_ml[static_cast<std::size_t>(step)]);
    exhale.x.push_back(step);
    exhale.y.push_back(curves.exhale_plotted_ml(step));
  }
  plot.series.push_back(std::move(inhale));
  plot.series.push_back(std::move(exhale));
}

Plot volume_plot(const std::string& title) {
  return Plot{title, "Step (iterations)", "Volume (ml)", {}};
}

Plot pv_loop_plot(const BreathingTimeline& timeline) {
  Plot plot{
      "Pressure-volume loop (single-compartment model)", "Pressure (cmH2O)", "Volume (ml)", {}};
  Series inhale{"Inhalation", {}, {}, "lines lc 1"};
  Series exhale{"Exhalation", {}, {}, "lines lc 2"};
  const double period = timeline.patient().pattern.period_s();
  constexpr int kSamples = 600;
  for (int k = 0; k <= kSamples; ++k) {
    const BreathingSample s = timeline.sample(period * k / kSamples * 0.999999);
    Series& limb = s.phase == Phase::inhale ? inhale : exhale;
    limb.x.push_back(s.pressure_cmh2o);
    limb.y.push_back(s.volume_ml);
  }
  plot.series = {std::move(inhale), std::move(exhale)};
  return plot;
}

}  // namespace lungstream::pv::cli
