// What the registration process tests share: a fresh output folder per test
// (under LUNGSTREAM_TEST_OUT), small text files, the model's skin markers
// and their fiducials CSV.
#pragma once

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "lungstream/sdk/registration.h"
#include "lungstream/sdk/stream.h"

namespace lungstream {

inline std::filesystem::path out_dir(const std::string& name) {
  const auto dir = std::filesystem::path(LUNGSTREAM_TEST_OUT) / name;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

inline void write_text(const std::filesystem::path& path, const std::string& text) { std::ofstream(path) << text; }

// Five skin markers on the built-in lung's chest (model LPS mm).
inline const std::vector<sdk::Fiducial> kModel = {{"sternum", {0, -140, 40}},  {"left", {150, -60, 0}},
                                                  {"right", {-150, -60, 10}}, {"navel", {0, -130, -180}},
                                                  {"spine", {0, 120, 0}}};

// A fiducials CSV of `fiducials` moved by `t` (six decimals).
inline std::string fiducials_csv(const std::vector<sdk::Fiducial>& fiducials, const sdk::RigidTransform& t) {
  std::string text = "name,x_mm,y_mm,z_mm\n";
  for (const sdk::Fiducial& f : fiducials) {
    const sdk::Point3 p = t.apply(f.position_mm);
    text += f.name + "," + std::to_string(p[0]) + "," + std::to_string(p[1]) + "," + std::to_string(p[2]) + "\n";
  }
  return text;
}

}  // namespace lungstream
