// The model surface as ICP queries it: its vertices in a k-d tree
// (nanoflann) with area-weighted vertex normals, so a point's closest vertex
// and the tangent plane there come from one lookup.
#pragma once

#include <Eigen/Dense>
#include <memory>

#include "lungstream/sdk/registration.h"

namespace lungstream::sdk::registration {

class SurfaceIndex {
 public:
  // Precondition: `model` checked (indices in range, coordinates finite).
  explicit SurfaceIndex(const SurfaceModel& model);
  ~SurfaceIndex();
  SurfaceIndex(const SurfaceIndex&) = delete;
  SurfaceIndex& operator=(const SurfaceIndex&) = delete;

  struct Nearest {
    Eigen::Vector3d vertex;
    Eigen::Vector3d normal;  // unit; zero for a vertex no triangle gives a normal
    double distance_mm;
  };
  Nearest nearest(const Eigen::Vector3d& point) const;

 private:
  struct Tree;
  const SurfaceModel& model_;
  std::vector<Eigen::Vector3f> normals_;
  std::unique_ptr<Tree> tree_;
};

}  // namespace lungstream::sdk::registration
