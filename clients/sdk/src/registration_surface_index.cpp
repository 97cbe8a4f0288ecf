#include "registration_surface_index.h"

#include <nanoflann.hpp>

namespace lungstream::sdk::registration {
namespace {

// nanoflann's view of the model's float positions.
struct VertexCloud {
  const std::vector<float>* positions;
  std::size_t kdtree_get_point_count() const { return positions->size() / 3; }
  float kdtree_get_pt(std::uint32_t index, std::size_t axis) const {
    return (*positions)[3 * std::size_t{index} + axis];
  }
  template <class Box>
  bool kdtree_get_bbox(Box&) const {
    return false;
  }
};

using KdTree = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<float, VertexCloud>,
                                                   VertexCloud, 3, std::uint32_t>;

Eigen::Vector3f vertex(const std::vector<float>& p, std::uint32_t i) {
  return {p[3 * std::size_t{i}], p[3 * std::size_t{i} + 1], p[3 * std::size_t{i} + 2]};
}

}  // namespace

struct SurfaceIndex::Tree {
  VertexCloud cloud;
  KdTree tree;
  explicit Tree(const std::vector<float>& positions)
      : cloud{&positions}, tree(3, cloud, nanoflann::KDTreeSingleIndexAdaptorParams(16)) {}
};

SurfaceIndex::SurfaceIndex(const SurfaceModel& model)
    : model_(model), normals_(model.positions_mm.size() / 3, Eigen::Vector3f::Zero()) {
  const std::vector<float>& p = model.positions_mm;
  // The cross product's length is twice the area: larger triangles weigh more.
  for (std::size_t t = 0; t + 2 < model.indices.size(); t += 3) {
    const std::uint32_t a = model.indices[t], b = model.indices[t + 1], c = model.indices[t + 2];
    const Eigen::Vector3f n = (vertex(p, b) - vertex(p, a)).cross(vertex(p, c) - vertex(p, a));
    normals_[a] += n;
    normals_[b] += n;
    normals_[c] += n;
  }
  for (Eigen::Vector3f& n : normals_) {
    const float length = n.norm();
    n = length > 0.0f ? Eigen::Vector3f(n / length) : Eigen::Vector3f::Zero();
  }
  tree_ = std::make_unique<Tree>(p);
}

SurfaceIndex::~SurfaceIndex() = default;

SurfaceIndex::Nearest SurfaceIndex::nearest(const Eigen::Vector3d& point) const {
  const Eigen::Vector3f query = point.cast<float>();
  std::uint32_t index = 0;
  float distance_squared = 0.0f;
  tree_->tree.knnSearch(query.data(), 1, &index, &distance_squared);
  const Eigen::Vector3d v = vertex(model_.positions_mm, index).cast<double>();
  return {v, normals_[index].cast<double>(), (point - v).norm()};
}

}  // namespace lungstream::sdk::registration
