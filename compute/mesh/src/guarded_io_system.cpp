// assimp's file access, limited to the mesh and the files beside it.
#include "guarded_io_system.h"

#include <algorithm>
#include <cstring>
#include <system_error>

#include "referenced_files.h"

namespace lungstream::mesh {
namespace fs = std::filesystem;

GuardedIoSystem::GuardedIoSystem(fs::path mesh, std::string importer_name, fs::path folder,
                                 bool allow_outside)
    : mesh_(std::move(mesh)),
      importer_name_(std::move(importer_name)),
      folder_(std::move(folder)),
      allow_outside_(allow_outside) {}

fs::path GuardedIoSystem::permitted(const char* file) const {
  if (file == nullptr) return {};
  if (importer_name_ == file) return mesh_;
  const fs::path path(file);
  if (!allow_outside_ && !lies_inside(folder_, path)) return {};
  // Regular files only: a FIFO or a device would stall or never end.
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) return {};
  return path;
}

void GuardedIoSystem::remember_refusal(const char* file) const {
  const std::string name = fs::path(file).lexically_normal().string();
  if (std::find(refused_.begin(), refused_.end(), name) == refused_.end()) refused_.push_back(name);
}

// A name that is simply missing is no refusal.
void GuardedIoSystem::remember_if_present(const char* file) const {
  std::error_code ec;
  if (file != nullptr && fs::exists(fs::path(file), ec)) remember_refusal(file);
}

bool GuardedIoSystem::Exists(const char* file) const {
  const fs::path path = permitted(file);
  if (path.empty()) {
    remember_if_present(file);
    return false;
  }
  return DefaultIOSystem::Exists(path.c_str());
}

Assimp::IOStream* GuardedIoSystem::Open(const char* file, const char* mode) {
  const bool reading = mode != nullptr && std::strchr(mode, 'w') == nullptr &&
                       std::strchr(mode, 'a') == nullptr && std::strchr(mode, '+') == nullptr;
  const fs::path path = reading ? permitted(file) : fs::path{};
  if (path.empty()) {
    remember_if_present(file);
    return nullptr;
  }
  return DefaultIOSystem::Open(path.c_str(), mode);
}

}  // namespace lungstream::mesh
