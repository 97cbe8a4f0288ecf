// The steps of a displayed frame that every mode shares: open the lung's
// source, sample it into the buffers (timed, topology changes counted), the
// push constants of one eye, the submission's depicts-to-submit time, and
// the --stats-json file.
#pragma once

#include <chrono>
#include <memory>
#include <string>

#include "frame_stats.h"
#include "lung_source.h"
#include "mesh_pipeline.h"
#include "view_options.h"

namespace lungstream::viewer {

// The local model with --mesh (with --fiducials' markers), else a live
// stream. Errors: the mesh's, the model's, the stream's (one line each).
Result<std::unique_ptr<LungSource>> open_lung_source(const ViewOptions& options, const ViewSetup& setup);

// lung.sample(seq) once it is due, or at a display loop's `display_ns`
// (LungSource::sample), its time in stats.sample_ms, a topology change
// logged and counted.
Result<DepictedBreath> sample_frame(LungSource& lung, int seq, MeshBuffers& buffers, FrameStats& stats,
                                    std::optional<std::int64_t> display_ns = std::nullopt);

// The lung's vertices are in model space; world_from_model places them (the
// registration), eye_from_world is the eye's view of the world.
ViewConstants view_constants(const Matrix4& eye_from_world, const Matrix4& world_from_model, const FieldOfView& fov,
                             ColourMode colour, const ViewOptions& options, int phase);

// At a submission: the stream time shown to now, on the server's clock.
void count_submission(const LungSource& lung, const DepictedBreath& depicted, FrameStats& stats);

// The statistics with the device's name. Error (io): the file cannot be written.
Status write_stats(const std::string& path, const FrameStats& stats, const std::string& device);

double ms_since(std::chrono::steady_clock::time_point start);

}  // namespace lungstream::viewer
