// The displacement field of seed section 3 and 3.1 (deform.h, build_model;
// docs/deformation-model.md, "Discretization").
#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <thread>

#include "lungstream/deform/deform.h"
#include "thread_pool.h"

namespace lungstream::deform {
namespace {

double smoothstep(double edge0, double edge1, double x) {
  const double t = std::clamp((x - edge0) / (edge1 - edge0), 0.0, 1.0);
  return t * t * (3 - 2 * t);
}

struct Surface {
  std::vector<double> normal;  // unit, xyz
  std::vector<double> area;    // a third of the incident triangles' area
  std::vector<double> volume_gradient;  // dV/dp per vertex, xyz, mm^2
};

Surface surface_of(const mesh::Mesh& m) {
  const std::size_t n = m.vertex_count();
  Surface s{std::vector<double>(3 * n, 0.0), std::vector<double>(n, 0.0), std::vector<double>(3 * n, 0.0)};
  const mesh::Bounds b = mesh::bounds(m.positions);
  const double o[3] = {(b.min[0] + b.max[0]) / 2, (b.min[1] + b.max[1]) / 2, (b.min[2] + b.max[2]) / 2};
  for (std::size_t t = 0; t < m.triangle_count(); ++t) {
    const std::uint32_t v[3] = {m.indices[3 * t], m.indices[3 * t + 1], m.indices[3 * t + 2]};
    double p[3][3];
    for (int k = 0; k < 3; ++k)
      for (int a = 0; a < 3; ++a) p[k][a] = double(m.positions[3 * std::size_t(v[k]) + std::size_t(a)]) - o[a];
    const double e1[3] = {p[1][0] - p[0][0], p[1][1] - p[0][1], p[1][2] - p[0][2]};
    const double e2[3] = {p[2][0] - p[0][0], p[2][1] - p[0][1], p[2][2] - p[0][2]};
    const double nx = e1[1] * e2[2] - e1[2] * e2[1], ny = e1[2] * e2[0] - e1[0] * e2[2],
                 nz = e1[0] * e2[1] - e1[1] * e2[0];
    const double third_area = std::sqrt(nx * nx + ny * ny + nz * nz) / 6;
    for (int k = 0; k < 3; ++k) {
      const std::size_t i = v[k];
      s.normal[3 * i] += nx;
      s.normal[3 * i + 1] += ny;
      s.normal[3 * i + 2] += nz;
      s.area[i] += third_area;
      // d/dp_k of p0.(p1 x p2)/6 is (p_{k+1} x p_{k+2})/6.
      const double* q = p[(k + 1) % 3];
      const double* r = p[(k + 2) % 3];
      s.volume_gradient[3 * i] += (q[1] * r[2] - q[2] * r[1]) / 6;
      s.volume_gradient[3 * i + 1] += (q[2] * r[0] - q[0] * r[2]) / 6;
      s.volume_gradient[3 * i + 2] += (q[0] * r[1] - q[1] * r[0]) / 6;
    }
  }
  for (std::size_t i = 0; i < n; ++i) {
    const double len = std::hypot(s.normal[3 * i], s.normal[3 * i + 1], s.normal[3 * i + 2]);
    for (std::size_t a = 0; a < 3; ++a) s.normal[3 * i + a] = len > 0 ? s.normal[3 * i + a] / len : 0.0;
  }
  return s;
}

// Component label per vertex, by walking the vertex graph.
std::vector<std::uint32_t> components_of(const mesh::VertexGraph& g, std::size_t& count) {
  const std::size_t n = g.offsets.size() - 1;
  constexpr std::uint32_t none = std::numeric_limits<std::uint32_t>::max();
  std::vector<std::uint32_t> label(n, none), stack;
  count = 0;
  for (std::uint32_t seed = 0; seed < n; ++seed) {
    if (label[seed] != none) continue;
    const auto id = std::uint32_t(count++);
    label[seed] = id;
    stack.assign(1, seed);
    while (!stack.empty()) {
      const std::uint32_t v = stack.back();
      stack.pop_back();
      for (std::uint32_t k = g.offsets[v]; k < g.offsets[v + 1]; ++k)
        if (label[g.neighbours[k]] == none) {
          label[g.neighbours[k]] = id;
          stack.push_back(g.neighbours[k]);
        }
    }
  }
  return label;
}

// Medial weight per vertex: how squarely its normal faces the midline. The
// midline is the middle of the bounds in x, trusted only when components lie
// on both sides of it (a left and a right lung).
std::vector<double> medial_weights(const mesh::Mesh& m, const Surface& s, const mesh::VertexGraph& g,
                                   bool& found) {
  const std::size_t n = m.vertex_count();
  std::size_t count = 0;
  const std::vector<std::uint32_t> label = components_of(g, count);
  std::vector<double> sum_x(count, 0.0), sum_w(count, 0.0);
  for (std::size_t i = 0; i < n; ++i) {
    sum_x[label[i]] += double(m.positions[3 * i]) * s.area[i];
    sum_w[label[i]] += s.area[i];
  }
  const mesh::Bounds b = mesh::bounds(m.positions);
  const double mid = (b.min[0] + b.max[0]) / 2;
  bool left = false, right = false;
  std::vector<double> medial_sign(count, 0.0);
  for (std::size_t c = 0; c < count; ++c) {
    const double cx = sum_w[c] > 0 ? sum_x[c] / sum_w[c] : mid;
    medial_sign[c] = cx > mid ? -1.0 : 1.0;
    (cx > mid ? left : right) = true;
  }
  found = left && right;
  std::vector<double> w(n, 0.0);
  if (!found) return w;
  for (std::size_t i = 0; i < n; ++i) w[i] = smoothstep(0.3, 0.8, s.normal[3 * i] * medial_sign[label[i]]);
  return w;
}

// Force sharing: u = (1 - share) q + share P u, P_ij = c_j A_j / sum_k c_k A_k
// over the neighbours j of i, by Jacobi rounds until the largest change is
// below tolerance. `q` and `u` hold `width` values per vertex.
int share_forces(const mesh::VertexGraph& g, const std::vector<double>& weight, const FieldParameters& p,
                 const std::vector<float>& q, std::vector<float>& u, std::size_t width, double& last_change) {
  const std::size_t n = weight.size();
  std::vector<float> row_weight(g.neighbours.size());
  for (std::size_t i = 0; i < n; ++i) {
    double total = 0;
    for (std::uint32_t k = g.offsets[i]; k < g.offsets[i + 1]; ++k) total += weight[g.neighbours[k]];
    for (std::uint32_t k = g.offsets[i]; k < g.offsets[i + 1]; ++k)
      row_weight[k] = total > 0 ? float(weight[g.neighbours[k]] / total) : 0.0f;
  }
  u = q;
  std::vector<float> next(u.size());
  const unsigned threads = p.threads ? p.threads : std::max(1u, std::thread::hardware_concurrency());
  ThreadPool pool(std::min<unsigned>(threads, unsigned(std::max<std::size_t>(1, n / 4096))));
  std::vector<double> change(pool.size());
  const auto keep = float(1 - p.share), pass = float(p.share);
  int round = 0;
  last_change = 0;
  while (round < p.max_iterations) {
    ++round;
    pool.run([&](unsigned member) {
      const auto [begin, end] = share_of(n, pool.size(), member, 64);
      double largest = 0;
      float acc[8];
      for (std::size_t i = begin; i < end; ++i) {
        std::fill(acc, acc + width, 0.0f);
        for (std::uint32_t k = g.offsets[i]; k < g.offsets[i + 1]; ++k) {
          const float w = row_weight[k];
          const float* from = &u[width * g.neighbours[k]];
          for (std::size_t a = 0; a < width; ++a) acc[a] += w * from[a];
        }
        for (std::size_t a = 0; a < width; ++a) {
          const float value = keep * q[width * i + a] + pass * acc[a];
          largest = std::max(largest, double(std::abs(value - u[width * i + a])));
          next[width * i + a] = value;
        }
      }
      change[member] = largest;
    });
    u.swap(next);
    last_change = *std::max_element(change.begin(), change.end());
    if (last_change < p.tolerance) break;
  }
  return round;
}

}  // namespace

Result<DeformationModel> build_model(const mesh::Mesh& m, const FieldParameters& p) {
  if (auto status = validate(p); !status) return status.error();
  if (m.vertex_count() < 4 || m.triangle_count() < 4)
    return invalid_argument("the deformation model needs a closed mesh, this one has " +
                            std::to_string(m.triangle_count()) + " triangles");
  for (std::uint32_t i : m.indices)
    if (i >= m.vertex_count()) return invalid_argument("mesh index out of range");
  const mesh::Topology topology = mesh::analyze(m);
  if (!topology.closed() || !topology.manifold() || !topology.oriented() || topology.unreferenced_vertices)
    return invalid_argument("the deformation model needs a closed, manifold, consistently oriented mesh (" +
                            std::to_string(topology.boundary_edges) + " boundary edges, " +
                            std::to_string(topology.nonmanifold_edges + topology.nonmanifold_vertices) +
                            " non-manifold edges and vertices, " + std::to_string(topology.inconsistent_edges) +
                            " inconsistent edges, " + std::to_string(topology.unreferenced_vertices) +
                            " unused vertices)");
  const double rest_mm3 = mesh::signed_volume_mm3(m.positions, m.indices);
  if (!(rest_mm3 > 0)) return invalid_argument("the mesh encloses no positive volume");

  const std::size_t n = m.vertex_count();
  const Surface surface = surface_of(m);
  const mesh::VertexGraph graph = mesh::vertex_graph(m);

  DeformationModel model;
  model.parameters = p;
  FieldReport& report = model.report;

  // Regional compliance: the pleural pressure gradient along gravity, the
  // nearly fixed mediastinal side.
  const std::array<double, 3> up = up_axis(p.posture);
  std::vector<double> height(n);
  double top = -std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < n; ++i) {
    height[i] = up[0] * double(m.positions[3 * i]) + up[1] * double(m.positions[3 * i + 1]) +
                up[2] * double(m.positions[3 * i + 2]);
    top = std::max(top, height[i]);
  }
  const std::vector<double> medial = medial_weights(m, surface, graph, report.mediastinum_found);
  std::vector<double> compliance(n), share_weight(n);
  for (std::size_t i = 0; i < n; ++i) {
    const double depth_cm = (top - height[i]) / 10.0;
    const double gravity = 1 + p.compliance_per_cmh2o * p.pleural_gradient_cmh2o_per_cm * depth_cm;
    compliance[i] = gravity * (1 - (1 - p.mediastinal_fraction) * medial[i]);
    share_weight[i] = compliance[i] * surface.area[i];
  }

  // Strain under a unit pressure, compliance x force direction: outward on the
  // costal surface, inferior on the diaphragmatic surface (the faces that look
  // down). Two fields, so that the diaphragm's weight can be calibrated
  // afterwards (sharing is linear). Sharing after the compliance is applied
  // keeps the displacement smooth where the compliance changes abruptly (the
  // rim between the mediastinal face and the base).
  std::vector<double> diaphragm(n);
  std::vector<float> q(6 * n);
  for (std::size_t i = 0; i < n; ++i) {
    diaphragm[i] = smoothstep(0.2, 0.7, -surface.normal[3 * i + 2]);
    for (std::size_t a = 0; a < 3; ++a)
      q[6 * i + a] = float(compliance[i] * (1 - diaphragm[i]) * surface.normal[3 * i + a]);
    q[6 * i + 3] = q[6 * i + 4] = 0.0f;
    q[6 * i + 5] = float(-compliance[i] * diaphragm[i]);
  }
  std::vector<float> u;
  report.iterations = share_forces(graph, share_weight, p, q, u, 6, report.last_change);

  // The settled strain is the displacement. Linear quantities for the
  // calibration: dV/ds of each field, and the dome's inferior motion.
  std::vector<double> costal(3 * n), dome(3 * n);
  double volume_costal = 0, volume_dome = 0, down_costal = 0, down_dome = 0, dome_area = 0;
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t a = 0; a < 3; ++a) {
      costal[3 * i + a] = double(u[6 * i + a]);
      dome[3 * i + a] = double(u[6 * i + 3 + a]);
      volume_costal += costal[3 * i + a] * surface.volume_gradient[3 * i + a];
      volume_dome += dome[3 * i + a] * surface.volume_gradient[3 * i + a];
    }
    if (diaphragm[i] >= 0.9) {
      ++report.dome_vertices;
      dome_area += surface.area[i];
      down_costal -= costal[3 * i + 2] * surface.area[i];
      down_dome -= dome[3 * i + 2] * surface.area[i];
    }
  }
  if (dome_area > 0) {
    down_costal /= dome_area;
    down_dome /= dome_area;
  }
  // (down_c + D down_d) / (vol_c + D vol_d) = k, k in mm per mm^3.
  const double k = p.diaphragm_mm_per_litre / 1e6;
  double gain = 1.0;
  const double denominator = down_dome - k * volume_dome;
  if (k > 0 && dome_area > 0 && denominator > 0) {
    const double solved = (k * volume_costal - down_costal) / denominator;
    if (solved >= 0 && std::isfinite(solved)) {
      gain = solved;
      report.calibrated = true;
    }
  }
  report.diaphragm_gain = gain;
  const double dv_ds = volume_costal + gain * volume_dome;
  if (!(dv_ds > 0)) return invalid_argument("the displacement field does not inflate this mesh");
  report.diaphragm_share = gain * volume_dome / dv_ds;
  report.dome_mm_per_litre = dome_area > 0 ? (down_costal + gain * down_dome) / dv_ds * 1e6 : 0.0;

  // Scale so that dV/ds = 1 ml, quantize to 16 bits (what every deformer
  // reads: half the bytes of floats), then take the volume polynomial of the
  // quantized field, so that it is exact for what is applied.
  const double to_ml = 1000.0 / dv_ds;
  std::vector<float> field(3 * n);
  double largest = 0;
  for (std::size_t j = 0; j < 3 * n; ++j) {
    field[j] = float((costal[j] + gain * dome[j]) * to_ml);
    largest = std::max(largest, double(std::abs(field[j])));
  }
  model.field_scale = float(largest / 32767.0);
  model.field.resize(3 * n);
  for (std::size_t j = 0; j < 3 * n; ++j) {
    const long step = std::lround(double(field[j]) / double(model.field_scale));
    model.field[j] = std::int16_t(std::clamp(step, -32767L, 32767L));
    field[j] = float(model.field[j]) * model.field_scale;
  }
  model.base = m.positions;
  model.indices = m.indices;
  model.volume = volume_polynomial(model.base, field, model.indices);
  model.rest_volume_ml = model.volume(0.0) / 1000.0;
  if (!(model.volume.c[1] > 0)) return invalid_argument("the displacement field does not inflate this mesh");
  return model;
}

}  // namespace lungstream::deform
