#include "local_lung.h"

#include <cmath>

namespace lungstream::viewer {

Result<LocalLung> LocalLung::open(const std::string& source, const pv::Patient* breathing, unsigned threads) {
  mesh::LoadOptions options;
  options.require_closed = breathing != nullptr;
  auto loaded = mesh::open_source(source, options);
  if (!loaded) return loaded.error();
  LocalLung lung;
  lung.rest_ = std::move(loaded->mesh);
  lung.positions_ = lung.rest_.positions;
  lung.normals_.resize(lung.positions_.size());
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
  return lung;
}

double LocalLung::period_s() const { return timeline_ ? timeline_->patient().pattern.period_s() : 0.0; }

Result<DepictedBreath> LocalLung::fill(double time_s, std::span<Vertex> out) {
  DepictedBreath depicted{time_s, 0.0, -1};
  if (deformer_) {
    const pv::BreathingSample sample = timeline_->sample(time_s);
    const double frc = timeline_->patient().pv.frc_ml;
    auto s = model_->scalar_for_breath(sample.volume_ml, frc);
    if (!s) return s.error();
    deformer_->deform(*s, positions_);
    deformer_->normals(positions_, normals_);
    depicted.volume_ml = model_->rest_volume_ml * sample.volume_ml / frc;
    depicted.phase = sample.phase == pv::Phase::inhale ? 0 : 1;
  } else {
    deform::vertex_normals(positions_, rest_.indices, normals_);
    depicted.volume_ml = mesh::volume_ml(rest_);
  }
  const std::vector<float>& rest = rest_.positions;
  for (std::size_t v = 0; v < out.size(); ++v) {
    double moved = 0;
    for (std::size_t i = 0; i < 3; ++i) {
      out[v].position[i] = positions_[3 * v + i];
      out[v].normal[i] = normals_[3 * v + i];
      const double d = double(positions_[3 * v + i]) - double(rest[3 * v + i]);
      moved += d * d;
    }
    out[v].scalar = float(std::sqrt(moved));
  }
  return depicted;
}

}  // namespace lungstream::viewer
