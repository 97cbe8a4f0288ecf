// A small derivative-free minimiser for the fits: the PV model's parameters
// (weights, timing) enter through a recurrence, so there is no cheap gradient.
#pragma once

#include <functional>
#include <vector>

namespace lungstream::pv::detail {

struct Minimum {
  std::vector<double> point;
  double value = 0.0;
};

// Nelder-Mead from `start` with initial simplex edges `steps` (one per
// coordinate). `cost` may return +infinity for points outside the domain.
Minimum nelder_mead(const std::function<double(const std::vector<double>&)>& cost,
                    std::vector<double> start, const std::vector<double>& steps,
                    int max_evaluations = 600, double tolerance = 1e-10);

}  // namespace lungstream::pv::detail
