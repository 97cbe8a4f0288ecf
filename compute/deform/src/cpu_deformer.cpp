// The CPU reference deformer, vertex normals and the factory (deform.h).
#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>
#include <string>
#include <thread>

#if defined(__x86_64__) || defined(__SSE2__)
#include <immintrin.h>
#endif

#include "lungstream/deform/deform.h"
#include "thread_pool.h"

namespace lungstream::deform {
namespace {

// Outputs larger than this bypass the cache with streaming stores: they do not
// fit in it anyway, and skipping the read-for-ownership of each output line
// saves a third of the memory traffic.
constexpr std::size_t kStreamingBytes = std::size_t{8} << 20;

void check_size(std::size_t got, std::size_t want, const char* what) {
  if (got != want)
    throw std::invalid_argument(std::string("deformer: ") + what + " has " + std::to_string(got) +
                                " floats, expected " + std::to_string(want));
}

// out[j] = base[j] + factor * field[j] for j in [begin, end) (floats).
void deform_span(const float* base, const std::int16_t* field, float factor, float* out, std::size_t begin,
                 std::size_t end, bool streaming) {
  std::size_t j = begin;
#if defined(__SSE2__)
  // Scalar until the output is 16-byte aligned, then 8 floats a step.
  while (j < end && (reinterpret_cast<std::uintptr_t>(out + j) & 15) != 0) {
    out[j] = base[j] + factor * float(field[j]);
    ++j;
  }
  const __m128 f = _mm_set1_ps(factor);
  for (; j + 8 <= end; j += 8) {
    const __m128i q = _mm_loadu_si128(reinterpret_cast<const __m128i*>(field + j));
    // Sign-extend 16 -> 32 bits: interleave with itself, shift right arithmetically.
    const __m128 lo = _mm_cvtepi32_ps(_mm_srai_epi32(_mm_unpacklo_epi16(q, q), 16));
    const __m128 hi = _mm_cvtepi32_ps(_mm_srai_epi32(_mm_unpackhi_epi16(q, q), 16));
    const __m128 a = _mm_add_ps(_mm_loadu_ps(base + j), _mm_mul_ps(f, lo));
    const __m128 b = _mm_add_ps(_mm_loadu_ps(base + j + 4), _mm_mul_ps(f, hi));
    if (streaming) {
      _mm_stream_ps(out + j, a);
      _mm_stream_ps(out + j + 4, b);
    } else {
      _mm_store_ps(out + j, a);
      _mm_store_ps(out + j + 4, b);
    }
  }
  if (streaming) _mm_sfence();
#else
  (void)streaming;
#endif
  for (; j < end; ++j) out[j] = base[j] + factor * float(field[j]);
}

#if defined(__x86_64__) && defined(__GNUC__)
#define LUNGSTREAM_HAVE_AVX2_PATH 1
// The same arithmetic 8 floats at a time with AVX2 (multiply, then add: no
// fused multiply-add, so the result is bit-identical to deform_span).
__attribute__((target("avx2"))) void deform_span_avx2(const float* base, const std::int16_t* field,
                                                      float factor, float* out, std::size_t begin,
                                                      std::size_t end, bool streaming) {
  std::size_t j = begin;
  while (j < end && (reinterpret_cast<std::uintptr_t>(out + j) & 31) != 0) {
    out[j] = base[j] + factor * float(field[j]);
    ++j;
  }
  const __m256 f = _mm256_set1_ps(factor);
  for (; j + 16 <= end; j += 16) {
    const __m128i q0 = _mm_loadu_si128(reinterpret_cast<const __m128i*>(field + j));
    const __m128i q1 = _mm_loadu_si128(reinterpret_cast<const __m128i*>(field + j + 8));
    const __m256 a = _mm256_add_ps(_mm256_loadu_ps(base + j), _mm256_mul_ps(f, _mm256_cvtepi32_ps(_mm256_cvtepi16_epi32(q0))));
    const __m256 b = _mm256_add_ps(_mm256_loadu_ps(base + j + 8), _mm256_mul_ps(f, _mm256_cvtepi32_ps(_mm256_cvtepi16_epi32(q1))));
    if (streaming) {
      _mm256_stream_ps(out + j, a);
      _mm256_stream_ps(out + j + 8, b);
    } else {
      _mm256_store_ps(out + j, a);
      _mm256_store_ps(out + j + 8, b);
    }
  }
  if (streaming) _mm_sfence();
  for (; j < end; ++j) out[j] = base[j] + factor * float(field[j]);
}
#endif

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
  CpuDeformer(std::shared_ptr<const DeformationModel> model, unsigned threads)
      : model_(std::move(model)), pool_(threads) {
#if defined(LUNGSTREAM_HAVE_AVX2_PATH)
    if (__builtin_cpu_supports("avx2")) kernel_ = deform_span_avx2;
#endif
    vertex_triangles(model_->indices, model_->vertex_count(), offsets_, triangles_);
  }

  std::string_view backend() const override { return "cpu"; }
  unsigned threads() const override { return pool_.size(); }
  const DeformationModel& model() const override { return *model_; }

  void deform(double s, std::span<float> positions) override {
    const std::size_t floats = model_->base.size();
    check_size(positions.size(), floats, "positions");
    const auto factor = float(s * double(model_->field_scale));
    const bool streaming = floats * sizeof(float) >= kStreamingBytes;
    const float* base = model_->base.data();
    const std::int16_t* field = model_->field.data();
    float* out = positions.data();
    // Shares in whole 64-byte lines of output.
    pool_.run([&](unsigned member) {
      const auto [begin, end] = share_of(floats, pool_.size(), member, 16);
      kernel_(base, field, factor, out, begin, end, streaming);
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
  std::shared_ptr<const DeformationModel> model_;
  std::vector<std::uint32_t> offsets_, triangles_;
  decltype(&deform_span) kernel_ = deform_span;  // the widest the CPU runs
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

Result<std::unique_ptr<Deformer>> make_deformer(std::shared_ptr<const DeformationModel> model,
                                                const DeformerOptions& options) {
  if (!model || model->vertex_count() == 0) return invalid_argument("deformer: no model");
  if (options.threads > 1024) return invalid_argument("deformer: at most 1024 threads");
  if (options.backend == Backend::vulkan)
    return Error{Error::Code::unsupported, "deformer: the Vulkan backend is chosen by lungstream::vulkan::make_deformer"};
  const unsigned threads = options.threads ? options.threads : std::max(1u, std::thread::hardware_concurrency());
  std::unique_ptr<Deformer> deformer = std::make_unique<CpuDeformer>(std::move(model), threads);
  if (options.backend == Backend::automatic)
    spdlog::info("deformer: cpu reference, {} threads (no GPU backend in this build)", threads);
  return deformer;
}

}  // namespace lungstream::deform
