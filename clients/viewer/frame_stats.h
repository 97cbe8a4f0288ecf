// The viewer's timings, one sample a rendered eye, and the --stats-json object
// made from them: frames_rendered, render_ms, sample_ms, depicts_to_submit_ms
// (each {p50, p99}; null where no frame measured it), topology_changes.
#pragma once

#include <nlohmann/json.hpp>
#include <vector>

namespace lungstream::viewer {

class FrameStats {
 public:
  void add_frame() { ++frames_; }
  void add_topology_change() { ++topology_changes_; }
  void add_render_ms(double ms) { render_ms_.push_back(ms); }
  void add_sample_ms(double ms) { sample_ms_.push_back(ms); }
  void add_depicts_to_submit_ms(double ms) { depicts_to_submit_ms_.push_back(ms); }
  std::size_t frames() const { return frames_; }
  nlohmann::json to_json() const;

 private:
  std::size_t frames_ = 0, topology_changes_ = 0;
  std::vector<double> render_ms_, sample_ms_, depicts_to_submit_ms_;
};

}  // namespace lungstream::viewer
