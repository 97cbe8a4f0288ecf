// lungstream-bench present: what sample() costs a headset per displayed
// frame (two frames of the built-in lung blended into a caller's buffer, in
// each output convention, with and without normals) next to the memory floor
// of writing the same bytes (memcpy in the same run), and the phase spread
// between headsets that the agreement test measured.
#include <chrono>
#include <fstream>
#include <iostream>
#include <memory>
#include <stdexcept>
#include <nlohmann/json.hpp>

#include "commands.h"
#include "lungstream/mesh/mesh.h"
#include "memory_floor.h"
#include "presenter.h"

namespace lungstream::bench {
namespace {

struct PresentOptions {
  std::vector<std::size_t> vertices{100'000, 1'000'000};
  int samples = 30;
  std::string agreement_json;  // the agreement test's spread.json
  bool json = false;
};

using Clock = std::chrono::steady_clock;
constexpr std::int64_t kFrameNs = 16'666'667;
constexpr double kDelayMs = 50;

struct Row {
  std::size_t vertices = 0;
  std::string convention;
  bool normals = false;
  double sample_ms = 0, floor_ms = 0;
  double frame_normals_ms = 0;  // what adding a frame costs the client's worker (normals wanted)
};

// Frame `seq` of one stream, breathed out a little more with each.
std::shared_ptr<const sdk::Frame> frame_of(const mesh::Mesh& lung, std::shared_ptr<const sdk::StreamDescription> stream,
                                           std::uint64_t seq) {
  auto f = std::make_shared<sdk::Frame>();
  f->seq = seq;
  f->generation = 1;
  f->depicts_time_ns = static_cast<std::int64_t>(seq - 1) * kFrameNs;
  f->positions_mm = lung.positions;
  for (float& p : f->positions_mm) p *= 1.0f - 0.01f * static_cast<float>(seq - 1);
  f->stream = std::move(stream);
  return f;
}

// Once a sample has asked for normals, each frame's are computed as it is
// added (on the client's worker thread): the median time of adding one, once
// as many frames as the SDK keeps have gone by (their buffers are reused; a
// fresh buffer's first touch costs a page fault a page, far more on a VM).
double time_frame_normals(sdk::Presenter& presenter, const mesh::Mesh& lung,
                          const std::shared_ptr<const sdk::StreamDescription>& stream, std::uint64_t& seq) {
  std::vector<double> times;
  for (std::size_t run = 0; run < sdk::FrameNormals::kKept + 8; ++run) {
    const std::shared_ptr<const sdk::Frame> f = frame_of(lung, stream, ++seq);
    const auto start = Clock::now();
    presenter.add(f, f->depicts_time_ns);
    if (run >= sdk::FrameNormals::kKept + 3)
      times.push_back(std::chrono::duration<double, std::milli>(Clock::now() - start).count());
  }
  return median(times);
}

// Two frames of one stream, the second breathed out a little.
std::shared_ptr<sdk::Presenter> presenter_for(const mesh::Mesh& lung,
                                              const std::shared_ptr<const sdk::StreamDescription>& stream) {
  sdk::PresentationOptions options;
  options.target_delay_ms = kDelayMs;
  auto presenter = std::make_shared<sdk::Presenter>(options);
  for (std::uint64_t seq = 1; seq <= 2; ++seq) {
    const std::shared_ptr<const sdk::Frame> f = frame_of(lung, stream, seq);
    presenter->add(f, f->depicts_time_ns);
  }
  return presenter;
}

std::shared_ptr<const sdk::StreamDescription> stream_of(const mesh::Mesh& lung) {
  auto stream = std::make_shared<sdk::StreamDescription>();
  stream->indices = lung.indices;
  stream->vertex_count = static_cast<std::uint32_t>(lung.vertex_count());
  stream->generation = 1;
  return stream;
}

// A failing sample is a broken invariant of the SDK: it throws.
// newest_seq is the newest frame added.
double time_sample(sdk::Presenter& presenter, sdk::VertexConvention convention, bool normals,
                   std::size_t vertices, int samples, std::uint64_t newest_seq) {
  std::vector<float> out(3 * vertices), n(normals ? 3 * vertices : 0);
  const sdk::SampleTarget target{out.data(), out.size(), normals ? n.data() : nullptr, n.size(), convention};
  // Halfway between the newest two frames: an interpolated sample.
  const std::int64_t display_ns = static_cast<std::int64_t>(kDelayMs * 1e6) +
                                  static_cast<std::int64_t>(newest_seq - 2) * kFrameNs + kFrameNs / 2;
  std::vector<double> times;
  for (int run = 0; run <= samples; ++run) {
    const auto start = Clock::now();
    const sdk::Result<sdk::SampleResult> r = presenter.sample(display_ns, target);
    const double ms = std::chrono::duration<double, std::milli>(Clock::now() - start).count();
    if (!r) throw std::runtime_error("sample: " + r.error().message);
    if (r->mode != sdk::SampleMode::interpolated) throw std::runtime_error("sample did not interpolate");
    if (run > 0) times.push_back(ms);  // the first builds the normals' vertex-to-triangle table
  }
  return median(times);
}

int run_present(const PresentOptions& o) {
  std::vector<Row> rows;
  for (const std::size_t vertices : o.vertices) {
    Result<mesh::Mesh> lung = mesh::builtin_lung(vertices);
    if (!lung) return report(lung.error());
    const std::shared_ptr<const sdk::StreamDescription> stream = stream_of(*lung);
    const std::shared_ptr<sdk::Presenter> presenter = presenter_for(*lung, stream);
    std::uint64_t seq = 2;
    const std::size_t n = lung->vertex_count();
    // The floor of writing what sample() writes: positions, and normals too.
    const double positions_floor_ms = memcpy_floor(3 * n * sizeof(float)).wall_ms;
    const double with_normals_floor_ms = memcpy_floor(6 * n * sizeof(float)).wall_ms;
    const std::pair<const char*, sdk::VertexConvention> conventions[] = {
        {"stream", sdk::VertexConvention::stream_lps_mm},
        {"openxr", sdk::VertexConvention::openxr},
        {"unity", sdk::VertexConvention::unity}};
    for (const auto& [name, convention] : conventions)
      for (const bool normals : {false, true}) {
        Row row{n, name, normals, time_sample(*presenter, convention, normals, n, o.samples, seq),
                normals ? with_normals_floor_ms : positions_floor_ms};
        if (normals) row.frame_normals_ms = time_frame_normals(*presenter, *lung, stream, seq);
        rows.push_back(row);
      }
  }
  nlohmann::ordered_json spread;
  if (!o.agreement_json.empty()) {
    std::ifstream in(o.agreement_json);
    spread = nlohmann::ordered_json::parse(in, nullptr, false);
    if (!in || spread.is_discarded())
      return report(invalid_argument("--agreement-json: cannot read " + o.agreement_json));
  }
  if (o.json) {
    nlohmann::ordered_json j;
    for (const Row& r : rows)
      j["sample"].push_back({{"vertices", r.vertices}, {"convention", r.convention}, {"normals", r.normals},
                             {"sample_ms", r.sample_ms}, {"memcpy_ms", r.floor_ms},
                             {"ratio", r.sample_ms / r.floor_ms},
                             {"frame_normals_ms", r.normals ? nlohmann::ordered_json(r.frame_normals_ms) : nullptr}});
    if (!spread.is_null()) j["phase_spread_ms"] = spread;
    std::cout << j.dump(2) << '\n';
    return kExitOk;
  }
  std::printf("%9s %-8s %-7s %11s %11s %7s %16s\n", "vertices", "output", "normals", "sample ms", "memcpy ms", "ratio",
              "frame normals ms");
  for (const Row& r : rows) {
    std::printf("%9zu %-8s %-7s %11.3f %11.3f %7.2f", r.vertices, r.convention.c_str(), r.normals ? "yes" : "no",
                r.sample_ms, r.floor_ms, r.sample_ms / r.floor_ms);
    if (r.normals) std::printf(" %16.3f", r.frame_normals_ms);
    std::printf("\n");
  }
  if (!spread.is_null()) std::printf("phase spread across headsets (ms): %s\n", spread.dump().c_str());
  return kExitOk;
}

}  // namespace

Command add_present_command(CLI::App& program) {
  auto options = std::make_shared<PresentOptions>();
  CLI::App* app = program.add_subcommand(
      "present", "sample() into a caller's buffer against the memory floor; the headsets' phase spread");
  app->add_option("--vertices", options->vertices, "Sizes of the built-in lung")->capture_default_str();
  app->add_option("--samples", options->samples, "Samples timed per case (median)")->capture_default_str();
  app->add_option("--agreement-json", options->agreement_json,
                  "The phase spread the agreement test wrote (build/tests/integration/out/"
                  "PresentationAgreement/spread.json)");
  app->add_flag("--json", options->json, "Print one JSON object instead of a table");
  return {app, [options] { return run_present(*options); }};
}

}  // namespace lungstream::bench
