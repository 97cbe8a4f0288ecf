// lungstream-bench codec: a breathing sequence of the built-in (or a loaded)
// lung through the frame codec, against raw floats, zstd and Draco.
//
// The pipeline is the server's: the PV timeline gives the volume, the
// deformation model the scalar, the CPU reference deformer the positions;
// they are quantized on the grid and encoded with a keyframe every
// --keyframe-interval-s, each predicted frame from the one before it. Every
// frame is decoded again, on this thread, and must equal the encoder's input
// bit for bit.
#include <spdlog/spdlog.h>
#include <zstd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "commands.h"
#include "draco_reference.h"
#include "join_floor.h"
#include "memory_floor.h"
#include "lungstream/codec/codec.h"
#include "lungstream/deform/deform.h"
#include "lungstream/mesh/mesh.h"
#include "lungstream/pv/pv.h"

namespace lungstream::bench {
namespace {

struct CodecOptions {
  std::string mesh = "builtin:100000";
  double hz = 60.0;
  double seconds = 10.0;
  double step_mm = codec::kDefaultStepMm;
  double keyframe_interval_s = 1.0;
  int reference_samples = 6;
  bool use_basis = true;
  bool json = false;
};

using Clock = std::chrono::steady_clock;
double ms_since(Clock::time_point start) {
  return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

struct Totals {
  std::size_t frames = 0, keyframes = 0;
  double bytes = 0, keyframe_bytes = 0;
  // Encode and decode each take the frame's checksum in their pass.
  double encode_ms = 0, keyframe_encode_ms = 0, decode_ms = 0, keyframe_decode_ms = 0;
  double decode_ms_max = 0;
  long double max_error_mm = 0;
  std::size_t basis_frames = 0, previous_frames = 0, intra_frames = 0;
  double zstd_bytes = 0, draco_bytes = 0;
  std::size_t reference_frames = 0;
  int draco_bits = 0;
};

std::size_t zstd_bytes(std::span<const float> xyz) {
  std::vector<std::uint8_t> out(ZSTD_compressBound(xyz.size_bytes()));
  const std::size_t n = ZSTD_compress(out.data(), out.size(), xyz.data(), xyz.size_bytes(), 3);
  if (ZSTD_isError(n)) throw std::runtime_error(std::string("zstd: ") + ZSTD_getErrorName(n));
  return n;
}

int run_codec(const CodecOptions& o) {
  if (!(o.hz > 0 && o.hz <= 1000) || !(o.seconds > 0 && o.seconds <= 3600) ||
      !(o.keyframe_interval_s > 0) || o.reference_samples < 1)
    return report(
        invalid_argument("codec: --hz must be in (0, 1000], --seconds in (0, 3600], "
                         "--keyframe-interval-s > 0, --reference-samples >= 1"));
  mesh::LoadOptions load;
  load.require_closed = true;
  const Result<mesh::LoadedMesh> loaded = mesh::open_source(o.mesh, load);
  if (!loaded) return report(loaded.error());
  const mesh::Mesh& m = loaded->mesh;
  const auto n = static_cast<std::uint32_t>(m.vertex_count());
  if (n > codec::kMaxVertexCount)
    return report(
        invalid_argument("codec: " + std::to_string(n) + " vertices exceed the codec limit"));
  spdlog::info("{}: {} vertices, {} triangles", loaded->source, n, m.triangle_count());

  auto t0 = Clock::now();
  Result<deform::DeformationModel> model_result = deform::build_model(m);
  if (!model_result) return report(model_result.error());
  auto model = std::make_shared<const deform::DeformationModel>(std::move(model_result).value());
  spdlog::info("deformation model in {:.0f} ms", ms_since(t0));
  Result<std::unique_ptr<deform::Deformer>> deformer =
      deform::make_cpu_deformer(model, 0, {});
  if (!deformer) return report(deformer.error());
  const pv::Patient patient;
  const Result<pv::BreathingTimeline> timeline = pv::BreathingTimeline::create(patient);
  if (!timeline) return report(timeline.error());

  const Result<codec::Grid> grid = codec::grid_around(model->base, o.step_mm);
  if (!grid) return report(grid.error());
  std::vector<float> field_mm(model->base.size());
  for (std::size_t v = 0; v < model->vertex_count(); ++v) {
    const std::array<float, 3> d = model->displacement(v);
    std::copy(d.begin(), d.end(), field_mm.begin() + static_cast<std::ptrdiff_t>(3 * v));
  }
  std::optional<codec::Basis> basis;
  std::size_t basis_bytes = 0;
  std::vector<std::uint8_t> coded_basis;
  if (o.use_basis) {
    const std::span<const float> fields[] = {field_mm};
    Result<codec::Basis> b = codec::make_basis(*grid, model->base, fields);
    if (!b) return report(b.error());
    basis = std::move(b).value();
    coded_basis.resize(codec::basis_bound(n, basis->field_count()));
    basis_bytes = *codec::encode_basis(*basis, coded_basis);
  }
  const codec::Basis* basis_ptr = basis ? &*basis : nullptr;
  std::vector<std::uint8_t> topology(codec::topology_bound(m.indices.size(), n));
  const Result<std::size_t> topology_bytes = codec::encode_topology(m.indices, n, topology);
  if (!topology_bytes) return report(topology_bytes.error());

  codec::FrameEncoder encoder(n, basis_ptr);
  codec::FrameDecoder decoder(n, basis_ptr);
  std::vector<std::uint8_t> payload(codec::frame_bound(n, basis ? basis->field_count() : 0));
  const std::size_t values = std::size_t{n} * 3;
  std::vector<float> positions(values);
  std::vector<std::int32_t> q(values), previous(values), decoded(values), decoded_previous(values);

  const auto frames = static_cast<std::size_t>(std::llround(o.seconds * o.hz));
  const auto key_every = std::max<std::size_t>(
      1, static_cast<std::size_t>(std::llround(o.keyframe_interval_s * o.hz)));
  const auto sample_every =
      std::max<std::size_t>(1, frames / static_cast<std::size_t>(o.reference_samples));
  Totals t;
  t.draco_bits = draco_quantization_bits(model->base, o.step_mm);
  for (std::size_t f = 0; f < frames; ++f) {
    const pv::BreathingSample sample = timeline->sample(static_cast<double>(f) / o.hz);
    const Result<double> s = model->scalar_for_breath(sample.volume_ml, patient.pv.frc_ml);
    if (!s) return report(s.error());
    (*deformer)->deform(*s, positions);
    if (Status st = codec::quantize(*grid, positions, q); !st) return report(st.error());

    const bool key = f % key_every == 0;
    t0 = Clock::now();
    std::uint64_t encoded_sum = 0, decoded_sum = 0;
    const Result<std::size_t> bytes = key ? encoder.encode_keyframe(q, payload, &encoded_sum)
                                          : encoder.encode_predicted(q, previous, payload, &encoded_sum);
    const double encode_ms = ms_since(t0);
    t.encode_ms += encode_ms;
    if (!bytes) return report(bytes.error());
    const std::span<const std::uint8_t> coded(payload.data(), *bytes);
    const codec::Prediction prediction = codec::read_frame_info(coded)->prediction;
    t.intra_frames += prediction == codec::Prediction::none;
    t.basis_frames += prediction == codec::Prediction::basis;
    t.previous_frames += prediction == codec::Prediction::previous;

    t0 = Clock::now();
    const Status st = decoder.decode(coded, decoded_previous, decoded, &decoded_sum);
    const double decode_ms = ms_since(t0);
    if (!st) throw std::runtime_error("frame " + std::to_string(f) + ": " + st.error().message);
    if (decoded != q || decoded_sum != codec::checksum(q) || encoded_sum != decoded_sum)
      throw std::runtime_error("frame " + std::to_string(f) + " is not reconstructed bit for bit");
    t.decode_ms += decode_ms;
    t.decode_ms_max = std::max(t.decode_ms_max, decode_ms);

    // In long double, so the measurement adds no rounding of its own at the
    // scale of the bound (double would show step/2 + 1e-14 at ties).
    for (std::size_t i = 0; i < values; ++i) {
      const long double exact = positions[i];
      const long double back = static_cast<long double>(grid->origin_mm[i % 3]) +
                               static_cast<long double>(decoded[i]) * grid->step_mm;
      t.max_error_mm = std::max(t.max_error_mm, std::abs(back - exact));
    }
    if (f % sample_every == 0) {
      t.zstd_bytes += static_cast<double>(zstd_bytes(positions));
      const Result<std::size_t> d = draco_mesh_bytes(positions, m.indices, t.draco_bits);
      if (!d) return report(d.error());
      t.draco_bytes += static_cast<double>(*d);
      ++t.reference_frames;
    }
    t.bytes += static_cast<double>(*bytes);
    if (key) {
      t.keyframe_bytes += static_cast<double>(*bytes);
      t.keyframe_decode_ms += decode_ms;
      t.keyframe_encode_ms += encode_ms;
      ++t.keyframes;
    }
    ++t.frames;
    std::swap(previous, q);
    std::swap(decoded_previous, decoded);
  }

  codec::StreamParams params;
  params.vertex_count = n;
  params.triangle_count = static_cast<std::uint32_t>(m.triangle_count());
  params.grid = *grid;
  params.topology = {topology.data(), *topology_bytes};
  params.basis = {coded_basis.data(), basis_bytes};
  const std::uint32_t field_count = basis ? basis->field_count() : 0;
  const JoinCost join = measure_join(params, field_count);
  // A frame's decode reads its prediction (the basis's anchor and fields, or
  // the reference) and writes the frame; the checksum reads the frame again:
  // a memcpy of half those bytes moves as many.
  const std::size_t frame_bytes = 12 * std::size_t{n} * (basis ? 3 + field_count : 3);
  const double frame_floor_ms = memcpy_floor(frame_bytes / 2).wall_ms;

  const double nf = static_cast<double>(t.frames), nv = static_cast<double>(n);
  const double predicted = nf - static_cast<double>(t.keyframes);
  nlohmann::ordered_json j;
  j["vertices"] = n;
  j["hz"] = o.hz;
  j["frames"] = t.frames;
  j["step_mm"] = o.step_mm;
  j["max_error_mm"] = static_cast<double>(t.max_error_mm);
  j["bits_per_vertex_per_frame"] = 8.0 * t.bytes / nf / nv;
  j["keyframe_bits_per_vertex"] = 8.0 * t.keyframe_bytes / static_cast<double>(t.keyframes) / nv;
  j["raw_float_bytes_per_frame"] = values * sizeof(float);
  j["zstd_float_bytes_per_frame"] = t.zstd_bytes / static_cast<double>(t.reference_frames);
  j["draco_bytes_per_frame"] = t.draco_bytes / static_cast<double>(t.reference_frames);
  j["encode_ms_per_frame"] = t.encode_ms / nf;
  j["decode_ms_per_frame"] = t.decode_ms / nf;
  // Beyond the keys: the detail behind the averages.
  j["bytes_per_frame"] = t.bytes / nf;
  j["predicted_bits_per_vertex"] =
      predicted > 0 ? 8.0 * (t.bytes - t.keyframe_bytes) / predicted / nv : 0.0;
  j["keyframe_encode_ms"] = t.keyframe_encode_ms / static_cast<double>(t.keyframes);
  j["keyframe_decode_ms"] = t.keyframe_decode_ms / static_cast<double>(t.keyframes);
  j["predicted_decode_ms"] = predicted > 0 ? (t.decode_ms - t.keyframe_decode_ms) / predicted : 0.0;
  j["decode_ms_max"] = t.decode_ms_max;
  j["frame_floor_ms"] = frame_floor_ms;
  j["decode_checksum_ratio_to_floor"] = t.decode_ms / nf / frame_floor_ms;
  j["join_decode_ms"] = join.decode_ms;
  j["join_floor_ms"] = join.floor_ms;
  j["join_ratio_to_floor"] = join.decode_ms / join.floor_ms;
  j["frames_from_basis"] = t.basis_frames;
  j["frames_from_previous"] = t.previous_frames;
  j["frames_intra"] = t.intra_frames;
  j["basis_bytes"] = basis_bytes;
  j["topology_bytes"] = *topology_bytes;
  j["draco_quantization_bits"] = t.draco_bits;
  j["reference_frames_sampled"] = t.reference_frames;
  j["mesh"] = loaded->source;
  if (o.json) {
    std::puts(j.dump(2).c_str());
    return kExitOk;
  }
  const double draco = j["draco_bytes_per_frame"].get<double>();
  std::printf(
      "codec: %s, %u vertices, %zu frames at %g Hz, step %g mm, keyframe every %zu frames\n",
      loaded->source.c_str(), n, t.frames, o.hz, o.step_mm, key_every);
  std::printf("  %-34s %14s %12s\n", "", "bytes/frame", "bits/vertex");
  const auto row = [&](const char* name, double bytes) {
    std::printf("  %-34s %14.0f %12.4f\n", name, bytes, 8.0 * bytes / nv);
  };
  row("raw float32 xyz", static_cast<double>(values * sizeof(float)));
  row("zstd float32 xyz (sampled)", j["zstd_float_bytes_per_frame"].get<double>());
  row("draco, one frame alone (sampled)", draco);
  row("lungstream, all frames", t.bytes / nf);
  row("lungstream, keyframes", t.keyframe_bytes / static_cast<double>(t.keyframes));
  if (predicted > 0) row("lungstream, predicted frames", (t.bytes - t.keyframe_bytes) / predicted);
  std::printf("  smaller than draco by %.1fx; max error %.9f mm (bound %.9f)\n",
              draco / (t.bytes / nf), static_cast<double>(t.max_error_mm), o.step_mm / 2);
  std::printf(
      "  frames from basis %zu, from previous %zu, intra %zu; basis %zu B, topology %zu B once\n",
      t.basis_frames, t.previous_frames, t.intra_frames, basis_bytes, *topology_bytes);
  std::printf(
      "  encode %.3f ms/frame; decode with its checksum %.3f ms/frame (keyframes %.3f, predicted "
      "%.3f, max %.3f)\n",
      t.encode_ms / nf, t.decode_ms / nf, j["keyframe_decode_ms"].get<double>(),
      j["predicted_decode_ms"].get<double>(), t.decode_ms_max);
  std::printf("  decode + checksum %.2fx their floor (%.3f ms); join %.1f ms, %.2fx its floor (%.1f ms)\n",
              j["decode_checksum_ratio_to_floor"].get<double>(), frame_floor_ms, join.decode_ms,
              join.decode_ms / join.floor_ms, join.floor_ms);
  return kExitOk;
}

}  // namespace

Command add_codec_command(CLI::App& program) {
  auto options = std::make_shared<CodecOptions>();
  CLI::App* app = program.add_subcommand(
      "codec", "Encode and decode a breathing sequence; compare with raw floats, zstd and Draco");
  app->add_option("--mesh", options->mesh, "Mesh source: builtin[:VERTICES] or a mesh file")
      ->capture_default_str();
  app->add_option("--hz", options->hz, "Frame rate")->capture_default_str();
  app->add_option("--seconds", options->seconds, "Length of the sequence")->capture_default_str();
  app->add_option("--step-mm", options->step_mm, "Quantization step (max error step/2)")
      ->capture_default_str();
  app->add_option("--keyframe-interval-s", options->keyframe_interval_s,
                  "Seconds between keyframes")
      ->capture_default_str();
  app->add_option("--reference-samples", options->reference_samples,
                  "Frames compressed with zstd and Draco for the reference columns")
      ->capture_default_str();
  app->add_flag("!--no-basis", options->use_basis,
                "Temporal prediction only (no deformation basis)");
  app->add_flag("--json", options->json, "Print one JSON object instead of the table");
  return {app, [options] { return run_codec(*options); }};
}

}  // namespace lungstream::bench
