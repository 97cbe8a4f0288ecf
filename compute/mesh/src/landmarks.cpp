#include "lungstream/mesh/landmarks.h"

#include <cmath>
#include <functional>

namespace lungstream::mesh {

std::vector<Landmark> lung_landmarks(std::span<const float> p) {
  const std::size_t n = p.size() / 3;
  // Each landmark maximises a score of the vertex (x, y, z).
  struct Extreme {
    const char* name;
    std::function<double(double, double, double)> score;
  };
  const Extreme extremes[] = {
      {"apex", [](double, double, double z) { return z; }},
      {"base", [](double, double, double z) { return -z; }},
      {"lateral", [](double x, double, double) { return std::abs(x); }},
      {"anterior", [](double, double y, double) { return -y; }},
      {"posterior", [](double, double y, double) { return y; }},
  };
  std::vector<Landmark> out;
  for (const bool left : {true, false}) {
    for (const Extreme& e : extremes) {
      std::size_t best = n;
      double best_score = 0.0;
      for (std::size_t v = 0; v < n; ++v) {
        if ((p[3 * v] > 0) != left) continue;
        const double s = e.score(static_cast<double>(p[3 * v]), static_cast<double>(p[3 * v + 1]),
                                 static_cast<double>(p[3 * v + 2]));
        if (best == n || s > best_score) best = v, best_score = s;
      }
      if (best == n) break;  // no vertex on this side
      out.push_back({std::string(e.name) + (left ? "_left" : "_right"),
                     {static_cast<double>(p[3 * best]), static_cast<double>(p[3 * best + 1]),
                      static_cast<double>(p[3 * best + 2])}});
    }
  }
  return out;
}

}  // namespace lungstream::mesh
