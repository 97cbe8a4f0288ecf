// Hostile mesh files the tests write for themselves, and a way to load one in
// a child process whose crash or exhausted memory fails the test, not the
// test binary.
#pragma once

#include <gtest/gtest.h>
#include <sys/resource.h>
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <string>

#include "lungstream/mesh/mesh.h"
#include "test_files.h"

namespace lungstream::mesh::testing {

// A binary PLY header that claims `vertices` vertices, followed by a few bytes.
inline std::string ply_claiming(std::uint64_t vertices, const std::string& padding = "") {
  return "ply\nformat binary_little_endian 1.0\n" + padding + "element vertex " +
         std::to_string(vertices) +
         "\nproperty float x\nproperty float y\nproperty float z\nelement face 1\n"
         "property list uchar int vertex_indices\nend_header\n" +
         std::string(64, '\0');
}

// glTF node lists: a chain of `levels` nodes with the mesh at its end, and a
// chain whose every node lists the next one twice.
inline std::string chain_of_nodes(std::size_t levels, bool twice = false) {
  std::string nodes = "[";
  for (std::size_t n = 0; n + 1 < levels; ++n) {
    const std::string next = std::to_string(n + 1);
    nodes += "{\"children\":[" + next + (twice ? "," + next : "") + "]},";
  }
  return nodes + "{\"mesh\":0}]";
}

// The bytes of a GLB the project writes (the lung, 1000 vertices).
inline std::string lung_glb(const TempDir& dir) {
  auto lung = builtin_lung(1'000);
  EXPECT_TRUE(lung.ok());
  const fs::path path = dir / "written.glb";
  EXPECT_TRUE(write_file(*lung, path).ok());
  std::string bytes(fs::file_size(path), '\0');
  std::ifstream(path, std::ios::binary).read(bytes.data(), std::streamsize(bytes.size()));
  return bytes;
}

inline void put_u32(std::string& bytes, std::size_t offset, std::uint32_t value) {
  std::memcpy(bytes.data() + offset, &value, 4);
}

// Caps this process's address space at what it maps now plus `extra` bytes,
// so that an allocation of gigabytes fails. AddressSanitizer reserves
// terabytes of shadow memory, so there the cap is left out.
inline void cap_address_space(std::uint64_t extra) {
#if !defined(__SANITIZE_ADDRESS__)
  unsigned long pages = 0;
  if (FILE* statm = std::fopen("/proc/self/statm", "r")) {
    if (std::fscanf(statm, "%lu", &pages) != 1) pages = 0;
    std::fclose(statm);
  }
  const rlim_t limit = rlim_t(pages) * rlim_t(sysconf(_SC_PAGESIZE)) + extra;
  const rlimit cap{limit, limit};
  setrlimit(RLIMIT_AS, &cap);
#else
  (void)extra;
#endif
}

// Loads `path` in a child process (address space capped at 512 MiB more than
// the test maps) and expects one parse error naming the file and `reason`. A
// crash, a load, or any other error (std::bad_alloc) fails the test.
inline void expect_refused_in_child(const fs::path& path, const std::string& reason,
                                    const LoadOptions& options = {}) {
  EXPECT_EXIT(
      {
        cap_address_space(std::uint64_t{512} << 20);
        const Result<LoadedMesh> r = load_file(path, options);
        const std::string message = r.ok() ? "loaded" : r.error().message;
        const bool refused = !r.ok() && r.error().code == Error::Code::parse &&
                             message.find(path.string()) != std::string::npos &&
                             message.find(reason) != std::string::npos &&
                             message.find('\n') == std::string::npos;
        std::fprintf(stderr, "%s: %s\n", refused ? "refused" : "unexpected", message.c_str());
        std::_Exit(refused ? 0 : 1);
      },
      ::testing::ExitedWithCode(0), "refused: ")
      << path;
}

}  // namespace lungstream::mesh::testing
