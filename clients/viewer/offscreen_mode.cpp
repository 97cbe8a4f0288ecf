// --offscreen: every frame samples the lung at its instant, then each eye is
// drawn, read back and written as PNG (and mask); frames.csv says what each
// frame depicts.
#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <chrono>
#include <filesystem>
#include <fstream>

#include "frame_stats.h"
#include "frame_view.h"
#include "lungstream/program/program.h"
#include "modes.h"
#include "png_writer.h"
#include "registration_view.h"
#include "renderer.h"

namespace lungstream::viewer {
namespace {
namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

Status write_eye(const OffscreenTarget& target, const ViewOptions& options, const ViewSetup& setup,
                 const std::string& stem) {
  const int w = int(target.extent().width), h = int(target.extent().height);
  std::vector<std::uint8_t> rgba(target.rgba().begin(), target.rgba().end());
  if (setup.colour == ColourMode::displacement) draw_displacement_legend(rgba, w, h);
  if (auto s = write_png_rgba(fs::path(options.out) / (stem + ".png"), w, h, rgba); !s) return s;
  if (!options.mask) return Ok{};
  std::vector<std::uint8_t> mask(std::size_t(w) * std::size_t(h));
  const std::span<const float> depth = target.depth();
  for (std::size_t i = 0; i < mask.size(); ++i) mask[i] = depth[i] < 1.0f ? 255 : 0;
  return write_png_grey(fs::path(options.out) / (stem + "-mask.png"), w, h, mask);
}

}  // namespace

int run_offscreen(const ViewOptions& options, const ViewSetup& setup) {
  auto opened = open_lung_source(options, setup);
  if (!opened) return program::report(opened.error());
  LungSource& lung = **opened;
  std::error_code ec;
  fs::create_directories(options.out, ec);
  if (ec || !fs::is_directory(options.out)) return program::report(io_error(options.out + ": cannot create the folder"));
  std::ofstream csv(fs::path(options.out) / "frames.csv");
  if (!csv) return program::report(io_error(options.out + "/frames.csv: cannot open for writing"));
  csv << "seq,time_s,volume_ml,phase\n";

  auto context = VulkanContext::create();
  if (!context) return program::report(context.error());
  spdlog::info("Vulkan device: {}", context->device_name());
  Renderer renderer(*context, options.alpha < 1);
  OffscreenTarget target(*context, renderer.render_pass(), {std::uint32_t(options.width), std::uint32_t(options.height)});
  MeshBuffers buffers(*context, options.marker_mm);
  const Matrix4 head =
      setup.head_from_world.value_or(front_view(world_bounds(lung.bounds(), setup.world_from_model), setup.fov));

  FrameStats stats;
  for (int seq = 0; seq < std::max(options.frames, 1); ++seq) {
    auto depicted = sample_frame(lung, seq, buffers, stats);
    if (!depicted) return program::report(depicted.error());
    for (Eye eye : setup.eyes) {
      const auto render_start = Clock::now();
      renderer.render(target, buffers,
                      view_constants(multiply(eye_from_head(eye, options.ipd_mm), head), setup.world_from_model,
                                     setup.fov, setup.colour, options, depicted->phase),
                      [&] { count_submission(lung, *depicted, stats); });
      stats.add_render_ms(ms_since(render_start));
      const std::string stem = fmt::format("frame-{:04d}-{}", seq, eye_name(eye));
      if (auto s = write_eye(target, options, setup, stem); !s) return program::report(s.error());
    }
    stats.add_frame();
    csv << fmt::format("{},{:.6f},{:.6f},{}\n", seq, depicted->time_s, depicted->volume_ml, depicted->phase)
        << std::flush;
  }
  csv.flush();
  if (!csv) return program::report(io_error(options.out + "/frames.csv: write failed"));
  spdlog::info("wrote {} frames ({} eye{} each) to {}", stats.frames(), setup.eyes.size(),
               setup.eyes.size() == 1 ? "" : "s", options.out);
  if (!options.stats_json.empty()) {
    if (auto written = write_stats(options.stats_json, stats, context->device_name()); !written)
      return program::report(written.error());
  }
  return program::kExitOk;
}

}  // namespace lungstream::viewer
