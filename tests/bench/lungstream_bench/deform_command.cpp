// lungstream-bench deform: per-frame cost of deform + quantize + readback on
// the CPU or the Vulkan path, next to the memory-bandwidth floor of the same
// bytes measured in the same run.
#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <random>

#include "commands.h"
#include "memory_floor.h"
#include "lungstream/codec/codec.h"
#include "lungstream/vulkan/vulkan.h"

namespace lungstream::bench {
namespace {

struct DeformOptions {
  std::size_t vertices = 1'000'000;
  std::string deformer = "vulkan", gpu;
  int frames = 60;
  unsigned threads = 0;
  bool json = false;
};

using Clock = std::chrono::steady_clock;

double ms_since(Clock::time_point start) {
  return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

// The cost of a frame does not depend on the lung's shape, only on its size:
// a lung-sized cloud and a random int16 field, as build_model stores it.
std::shared_ptr<deform::DeformationModel> synthetic_model(std::size_t vertices) {
  auto model = std::make_shared<deform::DeformationModel>();
  std::mt19937 rng(42);
  std::uniform_real_distribution<float> position(-150.0f, 150.0f);
  std::uniform_int_distribution<int> step(-4000, 4000);
  model->base.resize(3 * vertices);
  model->field.resize(3 * vertices);
  for (float& p : model->base) p = position(rng);
  for (std::int16_t& f : model->field) f = static_cast<std::int16_t>(step(rng));
  model->field_scale = 1e-3f;  // mm per step: up to 4 mm per unit s
  return model;
}

struct Measurement {
  std::string device;
  std::vector<double> frame_ms;
  double pipelined_ms = 0.0, floor_ms = 0.0, max_rel_error = 0.0;
  std::optional<double> cpu_ratio_to_floor;  // CPU time against the floor's, on the CPU path
  std::uint64_t bytes_per_frame = 0;
};

double max_relative_error(std::span<const float> got, std::span<const float> want) {
  double worst = 0.0;
  for (std::size_t i = 0; i < want.size(); ++i) {
    const double scale = std::max(std::abs(double(want[i])), 1e-30);
    worst = std::max(worst, std::abs(double(got[i]) - double(want[i])) / scale);
  }
  return worst;
}

Result<Measurement> measure_cpu(std::shared_ptr<deform::DeformationModel> model,
                                const DeformOptions& options, const codec::Grid& grid) {
  auto deformer = deform::make_cpu_deformer(model, options.threads, grid);
  if (!deformer) return deformer.error();
  const std::size_t n = model->vertex_count();
  Measurement m;
  m.device = "cpu, " + std::to_string((*deformer)->threads()) + " threads";
  // The CPU works in wait(), so the pipelined form costs what one frame does.
  std::vector<double> frame_cpu_ms;
  for (int frame = 0; frame <= options.frames; ++frame) {
    const double s = 100.0 + 400.0 * std::sin(frame * 0.1);
    const auto start = Clock::now();
    const double cpu_start = process_cpu_ms();
    auto ticket = (*deformer)->submit(s);
    if (!ticket) return ticket.error();
    if (auto out = (*deformer)->wait(*ticket); !out) return out.error();
    if (frame == 0) continue;  // warms up
    m.frame_ms.push_back(ms_since(start));
    frame_cpu_ms.push_back(process_cpu_ms() - cpu_start);
  }
  m.pipelined_ms = median(m.frame_ms);
  // Reads base (12 B) and field (6 B), writes positions and quantized (24 B).
  m.bytes_per_frame = 42ull * n;
  const Cost floor = memcpy_floor(21 * n);
  m.floor_ms = floor.wall_ms;
  m.cpu_ratio_to_floor = median(frame_cpu_ms) / floor.cpu_ms;
  return m;
}

Result<Measurement> measure_vulkan(std::shared_ptr<deform::DeformationModel> model,
                                   const DeformOptions& options, const codec::Grid& grid) {
  auto context = vulkan::Context::create(options.gpu);
  if (!context) return context.error();
  auto made = vulkan::VulkanDeformer::create(model, *context, grid);
  if (!made) return made.error();
  deform::Deformer& gpu = **made;
  const std::size_t n = model->vertex_count();
  Measurement m;
  m.device = (*context)->device().describe();
  auto scalar_of = [](int frame) { return 100.0 + 400.0 * std::sin(frame * 0.1); };
  for (int frame = 0; frame <= options.frames; ++frame) {
    const auto start = Clock::now();
    auto ticket = gpu.submit(scalar_of(frame));
    if (!ticket) return ticket.error();
    auto out = gpu.wait(*ticket);
    if (!out) return out.error();
    if (frame > 0) m.frame_ms.push_back(ms_since(start));
  }
  // Two frames in flight: what the server's steady state costs per frame.
  const auto start = Clock::now();
  std::uint64_t previous = 0;
  for (int frame = 0; frame < options.frames; ++frame) {
    auto ticket = gpu.submit(scalar_of(frame));
    if (!ticket) return ticket.error();
    if (previous != 0) {
      if (auto waited = gpu.wait(previous); !waited) return waited.error();
    }
    previous = *ticket;
  }
  if (auto last = gpu.wait(previous); !last) return last.error();
  m.pipelined_ms = ms_since(start) / options.frames;

  // The one pass reads base and field (24 B: the GPU holds the field as
  // floats) and writes positions and integers (24 B): 48 B of GPU memory
  // traffic, which a copy of 24 B moves; a discrete GPU then sends 24 B to
  // the host.
  const bool discrete = (*context)->device().kind == vulkan::DeviceKind::discrete;
  m.bytes_per_frame = 48ull * n + (discrete ? 24ull * n : 0);
  auto on_device = vulkan::copy_time_ms(**context, 24ull * n, false);
  if (!on_device) return on_device.error();
  m.floor_ms = *on_device;
  if (discrete) {
    auto to_host = vulkan::copy_time_ms(**context, 24ull * n, true);
    if (!to_host) return to_host.error();
    m.floor_ms += *to_host;
  }

  // Accuracy against the CPU reference at the last frame's s.
  const double s = scalar_of(options.frames);
  auto ticket = gpu.submit(s);
  if (!ticket) return ticket.error();
  auto out = gpu.wait(*ticket);
  if (!out) return out.error();
  auto cpu = deform::make_cpu_deformer(model, options.threads, grid);
  if (!cpu) return cpu.error();
  std::vector<float> reference(3 * n);
  (*cpu)->deform(s, reference);
  m.max_rel_error = max_relative_error(out->positions, reference);
  return m;
}

int run_deform(const DeformOptions& options) {
  if (options.vertices < 1 || options.vertices > 64'000'000)
    return report(invalid_argument("--vertices must be between 1 and 64 million"));
  if (options.frames < 3 || options.frames > 100000)
    return report(invalid_argument("--frames must be between 3 and 100000"));
  spdlog::info("building a {}-vertex model", options.vertices);
  auto model = synthetic_model(options.vertices);
  auto grid = codec::grid_around(model->base, codec::kDefaultStepMm);
  if (!grid) return report(grid.error());
  spdlog::info("measuring {} frames on the {} deformer", options.frames, options.deformer);
  auto m = options.deformer == "cpu" ? measure_cpu(model, options, *grid)
                                     : measure_vulkan(model, options, *grid);
  if (!m) return report(m.error());
  const double frame_ms = median(m->frame_ms);
  const double ratio = frame_ms / m->floor_ms;
  if (options.json) {
    const nlohmann::json j{{"vertices", options.vertices},
                           {"deformer", options.deformer},
                           {"device", m->device},
                           {"frame_ms_median", frame_ms},
                           {"pipelined_frame_ms", m->pipelined_ms},
                           {"floor_ms", m->floor_ms},
                           {"ratio_to_floor", ratio},
                           {"cpu_ratio_to_floor", m->cpu_ratio_to_floor ? nlohmann::json(*m->cpu_ratio_to_floor) : nlohmann::json()},
                           {"bytes_per_frame", m->bytes_per_frame},
                           {"max_rel_error_vs_cpu", m->max_rel_error}};
    std::cout << j.dump() << '\n';
  } else {
    std::cout << fmt::format(
        "{:>10} {:>8} {:>12} {:>14} {:>10} {:>8} {:>12}  {}\n{:>10} {:>8} {:>12.3f} {:>14.3f} "
        "{:>10.3f} {:>8.2f} {:>12.2e}  {}\n",
        "vertices", "deformer", "frame_ms", "pipelined_ms", "floor_ms", "ratio", "max_rel_err",
        "device", options.vertices, options.deformer, frame_ms, m->pipelined_ms, m->floor_ms, ratio,
        m->max_rel_error, m->device);
  }
  return kExitOk;
}

}  // namespace

Command add_deform_command(CLI::App& program) {
  auto options = std::make_shared<DeformOptions>();
  CLI::App* app = program.add_subcommand(
      "deform", "Per-frame deform + quantize + readback time against the memory-bandwidth floor");
  app->add_option("--vertices", options->vertices, "Vertices of the synthetic model")
      ->capture_default_str();
  app->add_option("--deformer", options->deformer, "cpu or vulkan")
      ->check(CLI::IsMember({"cpu", "vulkan"}))
      ->capture_default_str();
  app->add_option("--gpu", options->gpu, "Vulkan device, by name or index (default: the best)");
  app->add_option("--frames", options->frames, "Frames to time")->capture_default_str();
  app->add_option("--threads", options->threads, "CPU threads (0 = all cores)")
      ->capture_default_str();
  app->add_flag("--json", options->json, "Print one JSON object instead of a table");
  return {app, [options] { return run_deform(*options); }};
}

}  // namespace lungstream::bench
