#include "stream_model.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>

#include "lungstream/mesh/mesh.h"
#include "lungstream/proto/stream_codec.h"
#include "model_fiducials.h"

namespace lungstream::server {
namespace {

using Clock = std::chrono::steady_clock;
double ms_since(Clock::time_point start) {
  return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

v1::AnatomicalFrame::Posture wire_posture(deform::Posture posture) {
  switch (posture) {
    case deform::Posture::upright:
      return v1::AnatomicalFrame::POSTURE_UPRIGHT;
    case deform::Posture::supine:
      return v1::AnatomicalFrame::POSTURE_SUPINE;
    case deform::Posture::prone:
      return v1::AnatomicalFrame::POSTURE_PRONE;
    case deform::Posture::left_lateral:
      return v1::AnatomicalFrame::POSTURE_LEFT_LATERAL;
    case deform::Posture::right_lateral:
      return v1::AnatomicalFrame::POSTURE_RIGHT_LATERAL;
  }
  return v1::AnatomicalFrame::POSTURE_UNSPECIFIED;
}

// The model's field in mm per unit s, as the codec's basis wants it.
std::vector<float> field_mm(const deform::DeformationModel& model) {
  std::vector<float> out(model.base.size());
  for (std::size_t v = 0; v < model.vertex_count(); ++v) {
    const std::array<float, 3> d = model.displacement(v);
    std::copy(d.begin(), d.end(), out.begin() + static_cast<std::ptrdiff_t>(3 * v));
  }
  return out;
}

}  // namespace

Result<StreamModel> build_stream_model(const StreamModelOptions& options) {
  mesh::LoadOptions load;
  load.require_closed = true;  // the volume model needs a closed surface
  auto t0 = Clock::now();
  Result<mesh::LoadedMesh> loaded = mesh::open_source(options.mesh, load);
  if (!loaded) return loaded.error();
  const mesh::Mesh& m = loaded->mesh;
  if (m.vertex_count() > codec::kMaxVertexCount)
    return invalid_argument(loaded->source + ": " + std::to_string(m.vertex_count()) +
                            " vertices, more than the codec's " +
                            std::to_string(codec::kMaxVertexCount));
  if (loaded->report.format_differs_from_name)
    spdlog::warn("mesh {}: the content is {}, whatever the name says: read as {}", loaded->source,
                 loaded->report.format, loaded->report.format);
  spdlog::info("mesh {}: {} vertices, {} triangles, {:.2f} ml, loaded in {:.0f} ms", loaded->source,
               m.vertex_count(), m.triangle_count(), mesh::volume_ml(m), ms_since(t0));

  StreamModel out;
  out.source = loaded->source;
  out.posture = options.posture;
  auto fiducials = model_fiducials(options.fiducials_csv, m);
  if (!fiducials) return fiducials.error();
  out.fiducials = std::move(fiducials).value();
  spdlog::info("{} fiducials ({})", out.fiducials.size(),
               options.fiducials_csv.empty() ? "the mesh's landmarks" : options.fiducials_csv);
  t0 = Clock::now();
  deform::FieldParameters parameters;
  parameters.posture = options.posture;
  parameters.threads = options.threads;
  Result<deform::DeformationModel> built = deform::build_model(m, parameters);
  if (!built) return Error{built.error().code, loaded->source + ": " + built.error().message};
  out.model = std::make_shared<const deform::DeformationModel>(std::move(built).value());
  const deform::FieldReport& r = out.model->report;
  spdlog::info(
      "deformation model in {:.0f} ms: {} rounds of force sharing, posture {}, diaphragm {}, "
      "rest volume {:.1f} ml",
      ms_since(t0), r.iterations, deform::posture_name(options.posture),
      r.calibrated ? "calibrated" : "not calibrated", out.model->rest_volume_ml);

  Result<codec::Grid> grid = codec::grid_around(out.model->base, options.step_mm);
  if (!grid) return grid.error();
  out.grid = *grid;
  if (options.use_basis) {
    t0 = Clock::now();
    const std::vector<float> field = field_mm(*out.model);
    const std::span<const float> fields[] = {field};
    Result<codec::Basis> basis = codec::make_basis(out.grid, out.model->base, fields);
    if (!basis) return basis.error();
    out.basis = std::make_unique<codec::Basis>(std::move(basis).value());
    spdlog::info("codec basis from the model's field in {:.0f} ms", ms_since(t0));
  } else {
    spdlog::info("no codec basis (--no-basis): predicted frames use temporal prediction only");
  }
  return out;
}

void set_breathing(v1::StreamInfo& info, const Breathing& breathing) {
  const pv::Patient& p = breathing.patient;
  v1::BreathingParameters& b = *info.mutable_breathing();
  b.set_breaths_per_min(p.pattern.breaths_per_min);
  b.set_inspiratory_expiratory_ratio(p.pattern.inspiratory_ratio / p.pattern.expiratory_ratio);
  b.set_functional_residual_capacity_ml(p.pv.frc_ml);
  b.set_tidal_volume_ml(p.pv.tidal_ml);
  b.set_preset(breathing.preset);
  b.clear_pv_weights();
  for (double w : p.pv.weights) b.add_pv_weights(w);
  b.clear_pv_levels();
  for (double d : p.pv.levels) b.add_pv_levels(d);
  b.set_pv_steps(static_cast<std::uint32_t>(p.pv.steps));
  b.set_pv_fit_rms_ml(0.0);
}

Result<v1::StreamInfo> describe_stream(const StreamModel& model, const StreamDescription& d) {
  proto::StreamSetup setup;
  setup.stream_id = d.stream_id;
  setup.grid = model.grid;
  setup.vertex_count = model.vertex_count();
  setup.indices = model.model->indices;
  setup.basis = model.basis.get();
  setup.frame_rate_hz = d.frame_rate_hz;
  setup.keyframe_interval_frames = d.keyframe_interval_frames;
  Result<v1::StreamInfo> info = proto::describe_stream(setup);
  if (!info) return info.error();
  v1::AnatomicalFrame& frame = *info->mutable_anatomical_frame();
  frame.set_convention(v1::AnatomicalFrame::CONVENTION_LPS);
  frame.set_posture(wire_posture(model.posture));
  // The medial faces are found only when there are lungs on both sides.
  frame.set_side(model.model->report.mediastinum_found ? v1::AnatomicalFrame::SIDE_BOTH
                                                       : v1::AnatomicalFrame::SIDE_UNSPECIFIED);
  for (const v1::Fiducial& f : model.fiducials) *info->add_fiducials() = f;
  set_breathing(*info, d.breathing);
  info->set_stream_start_time_ns(d.stream_start_time_ns);
  return info;
}

}  // namespace lungstream::server
