// --pv-fit FILE: the patient constants that `lungstream-pv fit --json` prints
// (frc_ml, tidal_ml, weights, levels, steps, breaths_per_min, ie_ratio; the
// last two null for PV samples; ie_ratio is E over I). Other keys (rms_ml,
// samples, ...) are ignored.
//
// Contract: safe for untrusted files. read_pv_fit refuses files over
// kMaxPvFitBytes unread; both readers return one Error naming the file and the
// key at fault (never throw): invalid_argument for a missing or unreadable
// file, parse for malformed JSON, a missing frc_ml or tidal_ml, a key of the
// wrong type or a non-finite number. Values are range-checked later, with the
// whole patient (pv::validate).
#pragma once

#include <cstddef>
#include <filesystem>
#include <functional>
#include <optional>
#include <string_view>
#include <vector>

#include "lungstream/pv/pv.h"
#include "lungstream/result.h"

namespace lungstream::server {

inline constexpr std::size_t kMaxPvFitBytes = std::size_t{1} << 20;

struct PvFit {
  double frc_ml = 0.0;
  double tidal_ml = 0.0;
  std::optional<std::vector<double>> weights;
  std::optional<std::vector<double>> levels;
  std::optional<int> steps;
  std::optional<double> breaths_per_min;  // null in the file: keep the pattern's
  std::optional<double> ie_ratio;         // E over I
};

// `name` is used in error messages.
Result<PvFit> parse_pv_fit(std::string_view json_text, std::string_view name);
Result<PvFit> read_pv_fit(const std::filesystem::path& path);

// Writes the fit into patient, except the values whose flag (e.g. "--frc")
// `explicitly_given` says the user set. Weights without levels get the level
// divisors 1, 2, 3, ... as in eq. 7. Does not validate.
void apply_pv_fit(const PvFit& fit,
                  const std::function<bool(std::string_view flag)>& explicitly_given,
                  pv::Patient& patient);

}  // namespace lungstream::server
