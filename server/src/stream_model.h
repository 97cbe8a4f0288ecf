// What a stream is built from, once at start: the mesh, its deformation model,
// the quantization grid around it, the codec basis from the model's field, the
// fiducials clients register with, and the StreamInfo that describes it all.
//
// Contract: build_stream_model returns the Error of whichever step refused
// (mesh.h, deform.h, codec.h: io for an unreadable file, parse or
// invalid_argument for an unusable mesh) with the source named; it logs the
// mesh (vertices, triangles, ms) and the model. Allocates the model (about
// 20 bytes a vertex) and the basis (24 bytes a vertex).
#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "control.h"
#include "lungstream/codec/codec.h"
#include "lungstream/deform/deform.h"
#include "lungstream/proto/proto.h"

namespace lungstream::server {

struct StreamModelOptions {
  std::string mesh = "builtin:100000";
  deform::Posture posture = deform::Posture::upright;
  double step_mm = codec::kDefaultStepMm;
  bool use_basis = true;
  unsigned threads = 0;  // for the model's precomputation
  std::string fiducials_csv;  // model_fiducials.h; empty: the mesh's landmarks
};

struct StreamModel {
  std::string source;  // as open_source names it
  deform::Posture posture = deform::Posture::upright;
  std::shared_ptr<const deform::DeformationModel> model;
  codec::Grid grid;
  std::unique_ptr<codec::Basis> basis;  // null without a basis; a stable address for the codec
  std::vector<v1::Fiducial> fiducials;  // what StreamInfo publishes (model_fiducials.h)
  std::uint32_t vertex_count() const { return static_cast<std::uint32_t>(model->vertex_count()); }
  std::uint32_t triangle_count() const {
    return static_cast<std::uint32_t>(model->indices.size() / 3);
  }
};

Result<StreamModel> build_stream_model(const StreamModelOptions& options);

struct StreamDescription {
  std::string stream_id;
  double frame_rate_hz = 60.0;
  std::uint32_t keyframe_interval_frames = 60;
  Breathing breathing;
  std::int64_t stream_start_time_ns = 0;
};

// proto::describe_stream plus the anatomical frame (LPS, the posture, the
// side), the fiducials, the breathing and the start time.
Result<v1::StreamInfo> describe_stream(const StreamModel& model,
                                       const StreamDescription& description);
// Replaces the breathing parameters of a StreamInfo.
void set_breathing(v1::StreamInfo& info, const Breathing& breathing);

}  // namespace lungstream::server
