// The CPU reference deformer and vertex normals (deform.h).
#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <numeric>
#include <limits>
#include <optional>
#include <stdexcept>
#include <string>
#include <thread>
#include <utility>

#include "lungstream/deform/deform.h"
#include "cpu_kernels.h"
#include "lungstream/huge_pages.h"
#include "thread_pool.h"

namespace lungstream::deform {
namespace {

// Outputs larger than this bypass the cache with streaming stores: they do not
// fit in it anyway, and skipping the read-for-ownership of each output line
// saves a third of the memory traffic.
constexpr std::size_t kStreamingBytes = std::size_t{8} << 20;

// Vertices a member takes at a time in the fused pass: members take chunks in
// turn instead of fixed shares, so one slowed by another program's thread
// leaves its work to the others; large enough that taking one costs nothing.
constexpr std::size_t kChunkVertices = 8192;

// The largest magnitude of the model's coordinates; infinity when one is not finite.
double largest_magnitude(std::span<const float> values) {
  double largest = 0.0;
  for (float v : values) {
    if (!std::isfinite(v)) return std::numeric_limits<double>::infinity();
    largest = std::max(largest, double(std::abs(v)));
  }
  return largest;
}

void check_size(std::size_t got, std::size_t want, const char* what) {
  if (got != want)
    throw std::invalid_argument(std::string("deformer: ") + what + " has " + std::to_string(got) +
                                " floats, expected " + std::to_string(want));
}

void normals_span(std::span<const float> positions, std::span<const std::uint32_t> indices,
                  const std::uint32_t* offsets, const std::uint32_t* triangles, std::span<float> normals,
                  std::size_t begin, std::size_t end) {
  for (std::size_t v = begin; v < end; ++v) {
    double n[3] = {0, 0, 0};
    for (std::uint32_t k = offsets[v]; k < offsets[v + 1]; ++k) {
      const std::size_t t = triangles[k];
      const float* a = &positions[3 * std::size_t(indices[3 * t])];
      const float* b = &positions[3 * std::size_t(indices[3 * t + 1])];
      const float* c = &positions[3 * std::size_t(indices[3 * t + 2])];
      const double e1[3] = {double(b[0]) - double(a[0]), double(b[1]) - double(a[1]), double(b[2]) - double(a[2])};
      const double e2[3] = {double(c[0]) - double(a[0]), double(c[1]) - double(a[1]), double(c[2]) - double(a[2])};
      n[0] += e1[1] * e2[2] - e1[2] * e2[1];
      n[1] += e1[2] * e2[0] - e1[0] * e2[2];
      n[2] += e1[0] * e2[1] - e1[1] * e2[0];
    }
    const double len = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    for (std::size_t a = 0; a < 3; ++a) normals[3 * v + a] = len > 0 ? float(n[a] / len) : 0.0f;
  }
}

// Triangles around each vertex, in ascending order (compressed rows).
void vertex_triangles(std::span<const std::uint32_t> indices, std::size_t vertices,
                      std::vector<std::uint32_t>& offsets, std::vector<std::uint32_t>& triangles) {
  offsets.assign(vertices + 1, 0);
  for (std::uint32_t v : indices) ++offsets[v + 1];
  std::partial_sum(offsets.begin(), offsets.end(), offsets.begin());
  std::vector<std::uint32_t> fill(offsets.begin(), offsets.end() - 1);
  triangles.resize(indices.size());
  for (std::size_t c = 0; c < indices.size(); ++c) triangles[fill[indices[c]]++] = std::uint32_t(c / 3);
}

class CpuDeformer final : public Deformer {
 public:
  CpuDeformer(std::shared_ptr<const DeformationModel> model, unsigned threads, const codec::Grid& grid,
              CpuKernels kernels)
      : model_(std::move(model)),
        grid_(grid),
        largest_base_(largest_magnitude(model_->base)),
        kernels_(kernels),
        failures_(threads),
        pool_(threads) {
    vertex_triangles(model_->indices, model_->vertex_count(), offsets_, triangles_);
  }

  std::string_view backend() const override { return "cpu"; }
  unsigned threads() const override { return pool_.size(); }
  const DeformationModel& model() const override { return *model_; }
  const codec::Grid& grid() const override { return grid_; }

  // The work waits for wait(): on the CPU there is nothing to overlap it with.
  Result<std::uint64_t> submit(double s) override {
    const std::uint64_t ticket = next_ticket_++;
    Slot& slot = slots_[ticket % slots_.size()];
    slot.ticket = ticket;
    slot.s = s;
    slot.done = false;
    return ticket;
  }

  Result<Frame> wait(std::uint64_t ticket) override {
    Slot& slot = slots_[ticket % slots_.size()];
    if (ticket == 0 || slot.ticket != ticket)
      return invalid_argument("deformer: frame " + std::to_string(ticket) + " was never submitted or has expired");
    if (!slot.done) {
      if (auto status = deform_and_quantize(slot); !status) return status.error();
      slot.done = true;
    }
    return Frame{slot.positions, slot.quantized};
  }

  void deform(double s, std::span<float> positions) override {
    check_size(positions.size(), model_->base.size(), "positions");
    const float factor = factor_of(s);
    const bool streaming = positions.size_bytes() >= kStreamingBytes;
    // Shares in whole 64-byte lines of output.
    pool_.run([&](unsigned member) {
      const auto [begin, end] = share_of(positions.size(), pool_.size(), member, 16);
      kernels_.deform(model_->base.data(), model_->field.data(), factor, positions.data(), begin, end, streaming);
    });
  }

  void normals(std::span<const float> positions, std::span<float> normals) override {
    const std::size_t floats = model_->base.size();
    check_size(positions.size(), floats, "positions");
    check_size(normals.size(), floats, "normals");
    const std::size_t vertices = model_->vertex_count();
    pool_.run([&](unsigned member) {
      const auto [begin, end] = share_of(vertices, pool_.size(), member, 64);
      normals_span(positions, model_->indices, offsets_.data(), triangles_.data(), normals, begin, end);
    });
  }

 private:
  struct Slot {
    std::uint64_t ticket = 0;  // 0: never submitted
    double s = 0.0;
    bool done = false;
    HugePageVector<float> positions;
    HugePageVector<std::int32_t> quantized;
  };

  float factor_of(double s) const { return float(s * double(model_->field_scale)); }

  // FrameShare::bounded for the frame of `factor`: a position is at most the
  // largest base coordinate plus |factor| * 32768 (the largest int16 step),
  // and the margin covers the float and double roundings on the way.
  bool grid_coordinates_bounded(float factor) const {
    const double largest_position = (largest_base_ + std::abs(double(factor)) * 32768.0) * (1.0 + 1e-6);
    double largest_origin = 0.0;
    for (double o : grid_.origin_mm) largest_origin = std::max(largest_origin, std::abs(o));
    return (largest_position + largest_origin) / grid_.step_mm * (1.0 + 1e-6) < 67108864.0;  // 2^26
  }

  // Each member deforms and quantizes chunks of whole vertices in one pass.
  Status deform_and_quantize(Slot& slot) {
    const std::size_t vertices = model_->vertex_count();
    slot.positions.resize(3 * vertices);
    slot.quantized.resize(3 * vertices);
    const float factor = factor_of(slot.s);
    const FrameShare frame{model_->base.data(),
                           model_->field.data(),
                           factor,
                           slot.positions.data(),
                           slot.quantized.data(),
                           0,
                           0,
                           slot.positions.size() * sizeof(float) >= kStreamingBytes,
                           grid_coordinates_bounded(factor)};
    const std::size_t chunks = (vertices + kChunkVertices - 1) / kChunkVertices;
    std::atomic<std::size_t> next_chunk{0};
    pool_.run([&](unsigned member) {
      for (std::size_t chunk; (chunk = next_chunk.fetch_add(1, std::memory_order_relaxed)) < chunks;) {
        FrameShare share = frame;
        share.begin = 3 * chunk * kChunkVertices;
        share.end = 3 * std::min((chunk + 1) * kChunkVertices, vertices);
        if (Status status = kernels_.deform_and_quantize(grid_, share); !status) {
          failures_[member] = status.error();
          return;
        }
      }
    });
    for (std::optional<Error>& failure : failures_)
      if (failure) return *std::exchange(failure, std::nullopt);
    return Ok{};
  }

  std::shared_ptr<const DeformationModel> model_;
  codec::Grid grid_;
  double largest_base_;  // largest_magnitude(model_->base)
  std::vector<std::uint32_t> offsets_, triangles_;
  std::array<Slot, 2> slots_;
  std::uint64_t next_ticket_ = 1;
  CpuKernels kernels_;  // the widest the CPU runs
  std::vector<std::optional<Error>> failures_;  // one per member
  ThreadPool pool_;  // last: its threads use the members above
};

}  // namespace

void vertex_normals(std::span<const float> positions, std::span<const std::uint32_t> indices,
                    std::span<float> normals) {
  check_size(normals.size(), positions.size(), "normals");
  std::vector<std::uint32_t> offsets, triangles;
  vertex_triangles(indices, positions.size() / 3, offsets, triangles);
  normals_span(positions, indices, offsets.data(), triangles.data(), normals, 0, positions.size() / 3);
}

Result<std::unique_ptr<Deformer>> make_cpu_deformer(std::shared_ptr<const DeformationModel> model,
                                                    unsigned threads, const codec::Grid& grid) {
  if (!model || model->vertex_count() == 0) return invalid_argument("deformer: no model");
  if (threads > 1024) return invalid_argument("deformer: at most 1024 threads");
  if (auto status = codec::validate(grid); !status) return status.error();
  auto kernels = choose_cpu_kernels();
  if (!kernels) return kernels.error();
  if (threads == 0) threads = std::max(1u, std::thread::hardware_concurrency());
  return std::unique_ptr<Deformer>(std::make_unique<CpuDeformer>(std::move(model), threads, grid, *kernels));
}

}  // namespace lungstream::deform
