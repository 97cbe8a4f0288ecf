// Writes the seed corpus of every fuzz target: valid messages and payloads
// of the fixture stream, one file each, under DIR/<target>/.
#include <filesystem>
#include <fstream>
#include <iostream>
#include <string>

#include "fixture.h"

namespace {

namespace fs = std::filesystem;
using namespace lungstream;

void write(const fs::path& dir, const std::string& name, const std::string& bytes) {
  fs::create_directories(dir);
  std::ofstream out(dir / name, std::ios::binary);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  if (!out) throw std::runtime_error("cannot write " + (dir / name).string());
}

std::string str(std::span<const std::uint8_t> b) {
  return {reinterpret_cast<const char*>(b.data()), b.size()};
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::cerr << "usage: make_fuzz_corpus DIR\n";
    return 2;
  }
  const fs::path root = argv[1];
  const fuzz::Fixture& f = fuzz::fixture();
  const std::uint32_t n = f.surface.vertex_count();

  const v1::StreamInfo info = *proto::describe_stream(fuzz::fixture_setup());
  write(root / "stream_info", "with_basis", info.SerializeAsString());
  proto::StreamSetup plain = fuzz::fixture_setup();
  plain.basis = nullptr;
  write(root / "stream_info", "without_basis", proto::describe_stream(plain)->SerializeAsString());
  write(root / "topology", "fixture", info.topology());
  write(root / "basis", "fixture", info.codec().basis());

  proto::StreamEncoder stream(fuzz::kStreamId, n, &f.basis);
  write(root / "frame", "keyframe", stream.encode(1, f.reference)->SerializeAsString());
  write(root / "frame", "predicted", stream.encode(2, f.next, f.reference, 1)->SerializeAsString());

  codec::FrameEncoder intra(n, nullptr), with_basis(n, &f.basis);
  std::vector<std::uint8_t> buf(codec::frame_bound(n, 1));
  write(root / "frame_payload", "intra", str({buf.data(), *intra.encode_keyframe(f.next, buf)}));
  write(root / "frame_payload", "basis",
        str({buf.data(), *with_basis.encode_keyframe(f.next, buf)}));
  write(root / "frame_payload", "previous",
        str({buf.data(), *intra.encode_predicted(f.next, f.reference, buf)}));

  v1::Control control;
  control.set_stream_id(fuzz::kStreamId);
  control.set_protocol_version(proto::kProtocolVersion);
  control.set_client_id("client-1");
  control.mutable_keyframe_request()->set_reason(v1::KeyframeRequest::REASON_MISSING_FRAME);
  write(root / "control", "keyframe_request", control.SerializeAsString());
  control.mutable_breathing_change()->set_breaths_per_min(14.0);
  write(root / "control", "breathing_change", control.SerializeAsString());
  v1::ClientStatus status;
  status.set_stream_id(fuzz::kStreamId);
  status.set_protocol_version(proto::kProtocolVersion);
  status.set_frames_verified(600);
  status.mutable_registration()->set_rms_error_mm(1.5);
  write(root / "control", "status", status.SerializeAsString());
  return 0;
}
