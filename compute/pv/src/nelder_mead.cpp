#include "nelder_mead.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

namespace lungstream::pv::detail {

Minimum nelder_mead(const std::function<double(const std::vector<double>&)>& cost,
                    std::vector<double> start, const std::vector<double>& steps,
                    int max_evaluations, double tolerance) {
  const std::size_t n = start.size();
  std::vector<std::vector<double>> simplex(n + 1, start);
  for (std::size_t i = 0; i < n; ++i) simplex[i + 1][i] += steps[i];
  std::vector<double> values(n + 1);
  int evaluations = 0;
  auto evaluate = [&](const std::vector<double>& p) {
    ++evaluations;
    const double v = cost(p);
    return std::isnan(v) ? std::numeric_limits<double>::infinity() : v;
  };
  for (std::size_t i = 0; i <= n; ++i) values[i] = evaluate(simplex[i]);

  std::vector<std::size_t> order(n + 1);
  auto point_along = [&](const std::vector<double>& centroid, const std::vector<double>& worst,
                         double t) {
    std::vector<double> p(n);
    for (std::size_t k = 0; k < n; ++k) p[k] = centroid[k] + t * (worst[k] - centroid[k]);
    return p;
  };
  while (evaluations < max_evaluations) {
    std::iota(order.begin(), order.end(), 0);
    std::sort(order.begin(), order.end(), [&](auto a, auto b) { return values[a] < values[b]; });
    const std::size_t best = order.front(), worst = order.back(), second = order[n - 1];
    if (std::abs(values[worst] - values[best]) <= tolerance * (std::abs(values[best]) + tolerance))
      break;
    std::vector<double> centroid(n, 0.0);
    for (std::size_t i = 0; i < n; ++i)
      for (std::size_t k = 0; k < n; ++k) centroid[k] += simplex[order[i]][k] / double(n);

    const auto reflected = point_along(centroid, simplex[worst], -1.0);
    const double reflected_value = evaluate(reflected);
    if (reflected_value < values[best]) {
      const auto expanded = point_along(centroid, simplex[worst], -2.0);
      const double expanded_value = evaluate(expanded);
      if (expanded_value < reflected_value) {
        simplex[worst] = expanded, values[worst] = expanded_value;
      } else {
        simplex[worst] = reflected, values[worst] = reflected_value;
      }
      continue;
    }
    if (reflected_value < values[second]) {
      simplex[worst] = reflected, values[worst] = reflected_value;
      continue;
    }
    const auto contracted = point_along(centroid, simplex[worst], 0.5);
    const double contracted_value = evaluate(contracted);
    if (contracted_value < values[worst]) {
      simplex[worst] = contracted, values[worst] = contracted_value;
      continue;
    }
    for (std::size_t i = 1; i <= n; ++i) {  // shrink towards the best point
      auto& p = simplex[order[i]];
      for (std::size_t k = 0; k < n; ++k) p[k] = simplex[best][k] + 0.5 * (p[k] - simplex[best][k]);
      values[order[i]] = evaluate(p);
    }
  }
  const auto best =
      static_cast<std::size_t>(std::min_element(values.begin(), values.end()) - values.begin());
  return {simplex[best], values[best]};
}

}  // namespace lungstream::pv::detail
