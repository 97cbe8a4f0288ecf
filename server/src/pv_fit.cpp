#include "pv_fit.h"

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

namespace lungstream::server {
namespace {

using nlohmann::json;

Error bad(std::string_view name, const std::string& what) {
  return parse_error(std::string(name) + ": " + what);
}

Result<double> number(const json& object, const char* key, std::string_view name) {
  const json& value = object.at(key);
  if (!value.is_number() || !std::isfinite(value.get<double>()))
    return bad(name, std::string(key) + " must be a finite number");
  return value.get<double>();
}

Result<std::vector<double>> numbers(const json& object, const char* key, std::string_view name) {
  const json& value = object.at(key);
  // pv::validate bounds the levels; this only keeps a hostile file from
  // making us copy a huge array first.
  if (!value.is_array() || value.empty() || value.size() > 64)
    return bad(name, std::string(key) + " must be an array of 1 to 64 numbers");
  std::vector<double> out;
  for (const json& item : value) {
    if (!item.is_number() || !std::isfinite(item.get<double>()))
      return bad(name, std::string(key) + " must hold finite numbers only");
    out.push_back(item.get<double>());
  }
  return out;
}

// A key that may be absent or null.
bool present(const json& object, const char* key) {
  return object.contains(key) && !object.at(key).is_null();
}

}  // namespace

Result<PvFit> parse_pv_fit(std::string_view json_text, std::string_view name) {
  const json doc =
      json::parse(json_text.begin(), json_text.end(), nullptr, /*allow_exceptions=*/false);
  if (doc.is_discarded()) return bad(name, "not valid JSON");
  if (!doc.is_object()) return bad(name, "expected one JSON object (lungstream-pv fit --json)");
  PvFit fit;
  for (const char* key : {"frc_ml", "tidal_ml"})
    if (!present(doc, key)) return bad(name, std::string("missing ") + key);
  auto frc = number(doc, "frc_ml", name);
  if (!frc) return frc.error();
  fit.frc_ml = *frc;
  auto tidal = number(doc, "tidal_ml", name);
  if (!tidal) return tidal.error();
  fit.tidal_ml = *tidal;
  for (auto [key, target] :
       {std::pair{"weights", &fit.weights}, std::pair{"levels", &fit.levels}}) {
    if (!present(doc, key)) continue;
    auto values = numbers(doc, key, name);
    if (!values) return values.error();
    *target = std::move(values).value();
  }
  if (present(doc, "steps")) {
    auto steps = number(doc, "steps", name);
    if (!steps) return steps.error();
    if (*steps != std::floor(*steps) || *steps < 1 || *steps > 1e6)
      return bad(name, "steps must be a whole number from 1 to 1000000");
    fit.steps = static_cast<int>(*steps);
  }
  for (auto [key, target] :
       {std::pair{"breaths_per_min", &fit.breaths_per_min}, std::pair{"ie_ratio", &fit.ie_ratio}}) {
    if (!present(doc, key)) continue;
    auto value = number(doc, key, name);
    if (!value) return value.error();
    *target = *value;
  }
  if (fit.ie_ratio && !(*fit.ie_ratio > 0))
    return bad(name, "ie_ratio (E over I) must be positive");
  return fit;
}

Result<PvFit> read_pv_fit(const std::filesystem::path& path) {
  const std::string name = path.string();
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec))
    return invalid_argument(name + ": no such file (--pv-fit)");
  const auto size = std::filesystem::file_size(path, ec);
  if (ec) return invalid_argument(name + ": cannot read (--pv-fit)");
  if (size > kMaxPvFitBytes)
    return invalid_argument(name + ": " + std::to_string(size) +
                            " bytes, more than a fit (--pv-fit)");
  std::ifstream in(path, std::ios::binary);
  if (!in) return invalid_argument(name + ": cannot open (--pv-fit)");
  std::string text(static_cast<std::size_t>(size), '\0');
  in.read(text.data(), static_cast<std::streamsize>(size));
  if (in.gcount() != static_cast<std::streamsize>(size))
    return invalid_argument(name + ": read failed (--pv-fit)");
  return parse_pv_fit(text, name);
}

void apply_pv_fit(const PvFit& fit, const std::function<bool(std::string_view)>& explicitly_given,
                  pv::Patient& patient) {
  if (!explicitly_given("--frc")) patient.pv.frc_ml = fit.frc_ml;
  if (!explicitly_given("--tidal")) patient.pv.tidal_ml = fit.tidal_ml;
  if (fit.steps && !explicitly_given("--steps")) patient.pv.steps = *fit.steps;
  if (fit.weights && !explicitly_given("--weights")) {
    patient.pv.weights = *fit.weights;
    if (!fit.levels && !explicitly_given("--levels")) {
      patient.pv.levels.clear();
      for (std::size_t i = 0; i < fit.weights->size(); ++i)
        patient.pv.levels.push_back(static_cast<double>(i + 1));
    }
  }
  if (fit.levels && !explicitly_given("--levels")) patient.pv.levels = *fit.levels;
  if (fit.breaths_per_min && !explicitly_given("--breaths-per-min"))
    patient.pattern.breaths_per_min = *fit.breaths_per_min;
  if (fit.ie_ratio && !explicitly_given("--ie")) {
    patient.pattern.inspiratory_ratio = 1.0;
    patient.pattern.expiratory_ratio = *fit.ie_ratio;
  }
}

}  // namespace lungstream::server
