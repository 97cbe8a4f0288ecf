// Tables and plots of PV curves, shared by the curve and figure commands.
#pragma once

#include <string>

#include "csv.h"
#include "lungstream/pv/pv.h"
#include "plot.h"

namespace lungstream::pv::cli {

// Columns step,inhale_ml,exhale_ml,inhale_damping,exhale_damping; rows 0..N.
Table curve_table(const PvCurves& curves);

// Inhalation (solid) and plotted exhalation (dashed) of `curves`, labelled.
void add_curve_series(Plot& plot, const PvCurves& curves, const std::string& label,
                      int color_index);

// Volume against pressure over one breath of the timeline.
Plot pv_loop_plot(const BreathingTimeline& timeline);

Plot volume_plot(const std::string& title);

}  // namespace lungstream::pv::cli
