// The only files assimp may open while it reads a mesh: the mesh itself,
// under a name whose extension is the format its content was sniffed as (so
// assimp picks that importer, whatever the real name says), and regular files
// inside the mesh's folder (or anywhere, when allowed). Whatever else an
// importer asks for (an OBJ's mtllib /dev/zero, a buffer ../../etc/shadow)
// is refused and remembered, never opened.
#pragma once

#include <assimp/DefaultIOSystem.h>

#include <filesystem>
#include <string>
#include <vector>

namespace lungstream::mesh {

class GuardedIoSystem : public Assimp::DefaultIOSystem {
 public:
  // `importer_name` is what load_file passes to assimp in place of `mesh`;
  // `folder` is the mesh's canonical folder.
  GuardedIoSystem(std::filesystem::path mesh, std::string importer_name,
                  std::filesystem::path folder, bool allow_outside);

  bool Exists(const char* file) const override;
  Assimp::IOStream* Open(const char* file, const char* mode = "rb") override;

  // The names refused so far, in order, each once.
  const std::vector<std::string>& refused() const { return refused_; }

 private:
  // The real path to open for `file`, or empty when it may not be read.
  std::filesystem::path permitted(const char* file) const;
  void remember_refusal(const char* file) const;
  void remember_if_present(const char* file) const;

  std::filesystem::path mesh_;
  std::string importer_name_;
  std::filesystem::path folder_;
  bool allow_outside_;
  mutable std::vector<std::string> refused_;  // Exists() is const in assimp's interface
};

}  // namespace lungstream::mesh
