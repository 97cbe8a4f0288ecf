// What the ICP test and benchmark register: the built-in lung seen by a depth
// camera in front of the patient, placed in the world by a known transform,
// and a start 10 degrees and 20 mm off it.
#pragma once

#include <Eigen/Geometry>
#include <random>

#include "lungstream/mesh/mesh.h"
#include "lungstream/sdk/registration.h"

namespace lungstream::sdk::lung_cloud {

inline Eigen::Index at(std::size_t i) { return static_cast<Eigen::Index>(i); }

inline RigidTransform rigid(const Eigen::Matrix3d& r, const Eigen::Vector3d& t) {
  RigidTransform out;
  for (std::size_t i = 0; i < 3; ++i) {
    for (std::size_t j = 0; j < 3; ++j) out.rotation[i][j] = r(at(i), at(j));
    out.translation_mm[i] = t(at(i));
  }
  return out;
}

inline Eigen::Vector3d vertex(const mesh::Mesh& m, std::uint32_t i) {
  return {m.positions[3 * std::size_t{i}], m.positions[3 * std::size_t{i} + 1],
          m.positions[3 * std::size_t{i} + 2]};
}

// What a depth camera in front of the patient sees: points on the triangles
// facing anterior (-y in LPS), with Gaussian noise and uniform outliers.
inline std::vector<double> anterior_cloud(const mesh::Mesh& m, const RigidTransform& model_to_world,
                                   std::size_t count, double sigma_mm, double outlier_share) {
  std::vector<std::size_t> facing;
  std::vector<double> areas;
  for (std::size_t t = 0; t < m.triangle_count(); ++t) {
    const Eigen::Vector3d a = vertex(m, m.indices[3 * t]), b = vertex(m, m.indices[3 * t + 1]),
                          c = vertex(m, m.indices[3 * t + 2]);
    const Eigen::Vector3d n = (b - a).cross(c - a);
    if (n.normalized().y() < -0.3) {
      facing.push_back(t);
      areas.push_back(n.norm());
    }
  }
  std::mt19937_64 rng(15);
  std::discrete_distribution<std::size_t> pick(areas.begin(), areas.end());
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::normal_distribution<double> noise(0.0, sigma_mm);
  const mesh::Bounds box = mesh::bounds(m.positions);
  std::vector<double> cloud;
  for (std::size_t i = 0; i < count; ++i) {
    Eigen::Vector3d p;
    if (unit(rng) < outlier_share) {
      for (std::size_t a = 0; a < 3; ++a)
        p(at(a)) = box.min[a] - 50.0 + unit(rng) * (box.max[a] - box.min[a] + 100.0);
    } else {
      const std::size_t t = facing[pick(rng)];
      double u = unit(rng), v = unit(rng);
      if (u + v > 1.0) u = 1.0 - u, v = 1.0 - v;
      const Eigen::Vector3d a = vertex(m, m.indices[3 * t]), b = vertex(m, m.indices[3 * t + 1]),
                            c = vertex(m, m.indices[3 * t + 2]);
      p = a + u * (b - a) + v * (c - a) + Eigen::Vector3d(noise(rng), noise(rng), noise(rng));
    }
    const Point3 w = model_to_world.apply({p.x(), p.y(), p.z()});
    cloud.insert(cloud.end(), w.begin(), w.end());
  }
  return cloud;
}

inline RigidTransform truth() {
  return rigid(Eigen::AngleAxisd(0.4, Eigen::Vector3d(0.2, 1.0, -0.3).normalized()).toRotationMatrix(),
               {250.0, -40.0, 900.0});
}

// truth after a model-space motion of 10 degrees about an oblique axis and
// 20 mm: the start ICP is given.
inline RigidTransform perturbed(const RigidTransform& truth) {
  return truth.compose(rigid(Eigen::AngleAxisd(10.0 * M_PI / 180.0, Eigen::Vector3d(1.0, -0.5, 0.7).normalized())
                                 .toRotationMatrix(),
                             Eigen::Vector3d(12.0, -10.0, 13.0).normalized() * 20.0));
}

}  // namespace lungstream::sdk::lung_cloud
