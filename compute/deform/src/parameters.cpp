// Postures, backends and parameter validation.
#include <cmath>
#include <string>

#include "lungstream/deform/deform.h"

namespace lungstream::deform {

std::string_view posture_name(Posture posture) {
  switch (posture) {
    case Posture::upright: return "upright";
    case Posture::supine: return "supine";
    case Posture::prone: return "prone";
    case Posture::left_lateral: return "left-lateral";
    case Posture::right_lateral: return "right-lateral";
  }
  return "?";
}

Result<Posture> parse_posture(std::string_view text) {
  for (Posture p : {Posture::upright, Posture::supine, Posture::prone, Posture::left_lateral,
                    Posture::right_lateral})
    if (text == posture_name(p)) return p;
  return invalid_argument("posture must be upright, supine, prone, left-lateral or right-lateral, got '" +
                          std::string(text) + "'");
}

std::array<double, 3> up_axis(Posture posture) {
  // LPS: +x left, +y posterior, +z superior. Lying on the back, gravity pulls
  // posteriorly, so up is anterior (-y); lying on the left side, up is right (-x).
  switch (posture) {
    case Posture::upright: return {0, 0, 1};
    case Posture::supine: return {0, -1, 0};
    case Posture::prone: return {0, 1, 0};
    case Posture::left_lateral: return {-1, 0, 0};
    case Posture::right_lateral: return {1, 0, 0};
  }
  return {0, 0, 1};
}

Status validate(const FieldParameters& p) {
  auto in = [](double x, double lo, double hi) { return std::isfinite(x) && x >= lo && x <= hi; };
  if (!in(p.pleural_gradient_cmh2o_per_cm, 0, 2))
    return invalid_argument("pleural gradient must be between 0 and 2 cmH2O/cm");
  if (!in(p.compliance_per_cmh2o, 0, 1))
    return invalid_argument("compliance per cmH2O must be between 0 and 1");
  if (!in(p.diaphragm_mm_per_litre, 0, 200))
    return invalid_argument("diaphragm motion must be between 0 and 200 mm per litre");
  if (!in(p.mediastinal_fraction, 0, 1))
    return invalid_argument("mediastinal fraction must be between 0 and 1");
  if (!in(p.share, 0, 0.99)) return invalid_argument("force share must be between 0 and 0.99");
  if (!in(p.tolerance, 1e-9, 0.1)) return invalid_argument("tolerance must be between 1e-9 and 0.1");
  if (p.max_iterations < 1 || p.max_iterations > 100000)
    return invalid_argument("iterations must be between 1 and 100000");
  if (p.threads > 1024) return invalid_argument("threads must be at most 1024");
  return Ok{};
}

std::string_view backend_name(Backend backend) {
  switch (backend) {
    case Backend::cpu: return "cpu";
    case Backend::vulkan: return "vulkan";
    case Backend::automatic: return "auto";
  }
  return "?";
}

Result<Backend> parse_backend(std::string_view text) {
  for (Backend b : {Backend::cpu, Backend::vulkan, Backend::automatic})
    if (text == backend_name(b)) return b;
  return invalid_argument("deformer backend must be cpu, vulkan or auto, got '" + std::string(text) + "'");
}

}  // namespace lungstream::deform
