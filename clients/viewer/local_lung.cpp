#include "local_lung.h"

#include <algorithm>

namespace lungstream::viewer {

Result<std::unique_ptr<LocalLung>> LocalLung::open(const std::string& source, const pv::Patient* breathing,
                                                   unsigned threads, double start_s, double every_s,
                                                   std::vector<Point> fiducials_mm) {
  mesh::LoadOptions options;
  options.require_closed = breathing != nullptr;
  auto loaded = mesh::open_source(source, options);
  if (!loaded) return loaded.error();
  std::unique_ptr<LocalLung> owner(new LocalLung());
  LocalLung& lung = *owner;
  lung.start_s_ = start_s;
  lung.every_s_ = every_s;
  lung.fiducials_mm_ = std::move(fiducials_mm);
  lung.rest_ = std::move(loaded->mesh);
  if (breathing != nullptr) {
    auto timeline = pv::BreathingTimeline::create(*breathing);
    if (!timeline) return timeline.error();
    lung.timeline_ = std::make_unique<pv::BreathingTimeline>(std::move(timeline).value());
    auto model = deform::build_model(lung.rest_);
    if (!model) return Error{model.error().code, source + ": " + model.error().message};
    lung.model_ = std::make_shared<const deform::DeformationModel>(std::move(model).value());
    auto deformer = deform::make_cpu_deformer(lung.model_, threads, {});
    if (!deformer) return deformer.error();
    lung.deformer_ = std::move(deformer).value();
  }
  return owner;
}

Result<DepictedBreath> LocalLung::sample(int seq, std::optional<std::int64_t> display_ns, MeshBuffers& buffers) {
  const bool created = buffers.set_topology(rest_.vertex_count(), rest_.indices, fiducials_mm_);
  if (created) buffers.set_rest(rest_.positions);
  if (display_ns && !first_display_ns_) first_display_ns_ = display_ns;
  const double time_s =
      display_ns ? start_s_ + double(*display_ns - *first_display_ns_) * 1e-9 : start_s_ + seq * every_s_;
  auto depicted = fill(time_s, buffers.positions(), buffers.normals());
  if (depicted) depicted->topology_changed = created && seq > 0;
  return depicted;
}

double LocalLung::period_s() const { return timeline_ ? timeline_->patient().pattern.period_s() : 0.0; }

Result<DepictedBreath> LocalLung::fill(double time_s, std::span<float> positions, std::span<float> normals) {
  DepictedBreath depicted;
  depicted.time_s = time_s;
  if (deformer_) {
    const pv::BreathingSample sample = timeline_->sample(time_s);
    const double frc = timeline_->patient().pv.frc_ml;
    auto s = model_->scalar_for_breath(sample.volume_ml, frc);
    if (!s) return s.error();
    deformer_->deform(*s, positions);
    deformer_->normals(positions, normals);
    depicted.volume_ml = model_->rest_volume_ml * sample.volume_ml / frc;
    depicted.phase = sample.phase == pv::Phase::inhale ? 0 : 1;
  } else {
    std::copy(rest_.positions.begin(), rest_.positions.end(), positions.begin());
    deform::vertex_normals(positions, rest_.indices, normals);
    depicted.volume_ml = mesh::volume_ml(rest_);
  }
  return depicted;
}

}  // namespace lungstream::viewer
