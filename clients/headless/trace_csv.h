// --trace-csv: one row per verified frame, what the stream said it shows next
// to what the decoded mesh is:
//   seq,depicts_time_s,volume_ml,phase,mesh_volume_ml
// depicts_time_s is the frame's depicted instant on the server's clock
// (seconds since the Unix epoch), volume_ml the breathing volume the server
// sent, phase 0 inhalation, 1 exhalation, -1 unknown, and mesh_volume_ml the
// volume the decoded triangles enclose (the divergence theorem, in double).
//
// Contract: open returns an io Error naming the file; write is called from
// one thread at a time (the caller locks) and reports a failed write once at
// close().
#pragma once

#include <cstdio>
#include <memory>
#include <span>
#include <string>

#include "lungstream/sdk/stream.h"
#include "lungstream/result.h"

namespace lungstream::client {

// The volume a closed triangle mesh encloses, in ml (positions in mm).
double enclosed_volume_ml(std::span<const float> positions_mm,
                          std::span<const std::uint32_t> indices);

class TraceCsv {
 public:
  static Result<TraceCsv> open(const std::string& path);
  void write(const sdk::Frame& frame);
  // Flushes and closes; Error (io) when any row could not be written.
  Status close();

 private:
  struct Closer {
    void operator()(std::FILE* f) const { std::fclose(f); }
  };
  std::string path_;
  std::unique_ptr<std::FILE, Closer> file_;
  bool failed_ = false;
};

}  // namespace lungstream::client
