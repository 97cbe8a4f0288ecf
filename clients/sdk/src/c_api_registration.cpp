// The C API of registration.h: fiducial registration into an opaque result,
// its status on the client's status topic, and the marker-driven tracker.
#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "c_api_support.h"
#include "lungstream/sdk/lungstream_sdk.h"
#include "lungstream/sdk/registration.h"
#include "registration_math.h"

using lungstream::sdk::FiducialRegistration;
using lungstream::sdk::RegistrationTracker;
using lungstream::sdk::RigidTransform;
// fail, guarded, give, null_argument, read_options, from_c (c_api_support.h).
using namespace lungstream::sdk::c_api;

struct lungstream_registration {
  FiducialRegistration registration;
};
struct lungstream_registration_tracker {
  RegistrationTracker tracker;
};

namespace {

lungstream_result refuse(const std::string& message) {
  return fail(LUNGSTREAM_ERROR_INVALID_ARGUMENT, message.c_str());
}

lungstream_rigid_transform to_c(const RigidTransform& t) {
  lungstream_rigid_transform c{};
  for (std::size_t i = 0; i < 3; ++i) {
    for (std::size_t j = 0; j < 3; ++j) c.rotation[3 * i + j] = t.rotation[i][j];
    c.translation_mm[i] = t.translation_mm[i];
  }
  c.scale = t.scale;
  return c;
}


// A caller's array of lungstream_fiducial: its stride is the caller's
// struct_size, which every element carries.
lungstream_result read_fiducials(const lungstream_fiducial* in, size_t count, const char* which,
                                 std::vector<lungstream::sdk::Fiducial>& out) {
  if (count == 0) return LUNGSTREAM_OK;
  if (in == nullptr) return null_argument(which);
  if (count > lungstream::sdk::kMaxFiducials)
    return refuse(std::string(which) + ": " + std::to_string(count) + " fiducials, more than " +
                  std::to_string(lungstream::sdk::kMaxFiducials));
  const std::size_t stride = in->struct_size;
  const auto* bytes = reinterpret_cast<const unsigned char*>(in);
  out.reserve(count);
  for (std::size_t i = 0; i < count; ++i) {
    const auto* element = reinterpret_cast<const lungstream_fiducial*>(bytes + i * stride);
    lungstream_fiducial f{};
    if (element->struct_size != stride || !lungstream::sdk::copy_in(element, &f))
      return fail(LUNGSTREAM_ERROR_STRUCT_SIZE,
                  (std::string(which) + "[" + std::to_string(i) +
                   "]: struct_size unknown to this library or unlike the array's first")
                      .c_str());
    if (f.name == nullptr) return refuse(std::string(which) + "[" + std::to_string(i) + "].name is NULL");
    out.push_back({f.name, {f.position_mm[0], f.position_mm[1], f.position_mm[2]}});
  }
  return LUNGSTREAM_OK;
}

lungstream_result read_registration_options(const lungstream_registration_options* in,
                                            size_t measured_count,
                                            lungstream::sdk::PairedPointOptions& out) {
  lungstream_registration_options o;
  if (const lungstream_result r =
          read_options_or_init(in, &o, lungstream_registration_options_init, "lungstream_registration_options");
      r != LUNGSTREAM_OK)
    return r;
  if (o.weight_count != 0) {
    if (o.weights == nullptr) return null_argument("options.weights");
    if (o.weight_count != measured_count)
      return refuse(std::to_string(o.weight_count) + " weights for " + std::to_string(measured_count) +
                    " measured fiducials");
    out.weights.assign(o.weights, o.weights + o.weight_count);
  }
  out.estimate_scale = o.estimate_scale != 0;
  out.fle_rms_mm = o.fle_rms_mm;
  out.outlier_sigmas = o.outlier_sigmas;
  out.outlier_min_mm = o.outlier_min_mm;
  return LUNGSTREAM_OK;
}

lungstream::sdk::RegistrationStatus status_at(const lungstream_registration* registration, double good_tre_mm) {
  return registration ? lungstream::sdk::status_of(registration->registration, good_tre_mm)
                      : lungstream::sdk::RegistrationStatus{};
}

lungstream_result check_good_tre(double good_tre_mm) {
  return good_tre_mm > 0.0 && std::isfinite(good_tre_mm) ? LUNGSTREAM_OK
                                                         : refuse("good_tre_mm must be a positive number");
}

}  // namespace

extern "C" {

void lungstream_registration_options_init(lungstream_registration_options* options) {
  if (options == nullptr) return;
  const lungstream::sdk::PairedPointOptions defaults;
  *options = {};
  options->struct_size = sizeof *options;
  options->outlier_sigmas = defaults.outlier_sigmas;
  options->outlier_min_mm = defaults.outlier_min_mm;
}

lungstream_result lungstream_register_fiducials(const lungstream_fiducial* model, size_t model_count,
                                                const lungstream_fiducial* measured, size_t measured_count,
                                                const lungstream_registration_options* options,
                                                lungstream_registration** out) {
  return guarded([&] {
    if (out == nullptr) return null_argument("out");
    *out = nullptr;
    std::vector<lungstream::sdk::Fiducial> model_set, measured_set;
    if (const lungstream_result r = read_fiducials(model, model_count, "model", model_set); r != LUNGSTREAM_OK)
      return r;
    if (const lungstream_result r = read_fiducials(measured, measured_count, "measured", measured_set);
        r != LUNGSTREAM_OK)
      return r;
    lungstream::sdk::PairedPointOptions o;
    if (const lungstream_result r = read_registration_options(options, measured_count, o); r != LUNGSTREAM_OK)
      return r;
    auto fitted = lungstream::sdk::register_fiducials(model_set, measured_set, o);
    if (!fitted) return fail(fitted.error());
    *out = new lungstream_registration{std::move(fitted).value()};
    return LUNGSTREAM_OK;
  });
}

void lungstream_registration_free(lungstream_registration* registration) { delete registration; }

lungstream_result lungstream_registration_get_info(const lungstream_registration* registration,
                                                   lungstream_registration_info* info) {
  return guarded([&] {
    if (registration == nullptr) return null_argument("registration");
    if (info == nullptr) return null_argument("info");
    const FiducialRegistration& r = registration->registration;
    lungstream_registration_info c{};
    c.struct_size = sizeof c;
    c.fiducials_used = static_cast<uint32_t>(r.fiducials_used());
    c.model_to_world = to_c(r.model_to_world);
    c.fre_mm = r.fre_mm;
    c.fle_rms_mm = r.fle_rms_mm;
    c.fle_estimated = r.fle_estimated ? 1 : 0;
    c.outlier_count = static_cast<uint32_t>(r.outliers().size());
    return give(c, info, "lungstream_registration_info");
  });
}

lungstream_result lungstream_registration_residual(const lungstream_registration* registration, uint32_t index,
                                                   lungstream_fiducial_residual* out) {
  return guarded([&] {
    if (registration == nullptr) return null_argument("registration");
    if (out == nullptr) return null_argument("out");
    const auto& residuals = registration->registration.residuals;
    if (index >= residuals.size()) return refuse("residual index past fiducials_used");
    lungstream_fiducial_residual c{};
    c.struct_size = sizeof c;
    c.outlier = residuals[index].outlier ? 1 : 0;
    c.name = residuals[index].name.c_str();
    c.residual_mm = residuals[index].residual_mm;
    c.leave_one_out_mm = residuals[index].leave_one_out_mm;
    return give(c, out, "lungstream_fiducial_residual");
  });
}

lungstream_result lungstream_registration_predicted_tre(const lungstream_registration* registration,
                                                        const double target_model_mm[3], double* tre_mm) {
  return guarded([&] {
    if (registration == nullptr) return null_argument("registration");
    if (target_model_mm == nullptr) return null_argument("target_model_mm");
    if (tre_mm == nullptr) return null_argument("tre_mm");
    const lungstream::sdk::Point3 target{target_model_mm[0], target_model_mm[1], target_model_mm[2]};
    for (const double c : target)
      if (!std::isfinite(c)) return refuse("target_model_mm has a non-finite coordinate");
    *tre_mm = registration->registration.predicted_tre_mm(target);
    return LUNGSTREAM_OK;
  });
}

lungstream_result lungstream_registration_get_status(const lungstream_registration* registration,
                                                     double good_tre_mm, lungstream_registration_status* status) {
  return guarded([&] {
    if (registration == nullptr) return null_argument("registration");
    if (status == nullptr) return null_argument("status");
    if (const lungstream_result r = check_good_tre(good_tre_mm); r != LUNGSTREAM_OK) return r;
    const lungstream::sdk::RegistrationStatus s = status_at(registration, good_tre_mm);
    lungstream_registration_status c{};
    c.struct_size = sizeof c;
    c.quality = static_cast<uint32_t>(s.quality);
    c.fre_mm = s.fre_mm;
    c.fiducials_used = s.fiducials_used;
    return give(c, status, "lungstream_registration_status");
  });
}

lungstream_result lungstream_client_set_registration(lungstream_client* client,
                                                     const lungstream_registration* registration,
                                                     double good_tre_mm) {
  return guarded([&] {
    if (client == nullptr) return null_argument("client");
    if (registration != nullptr)
      if (const lungstream_result r = check_good_tre(good_tre_mm); r != LUNGSTREAM_OK) return r;
    client->client->set_registration(status_at(registration, good_tre_mm));
    return LUNGSTREAM_OK;
  });
}

void lungstream_registration_tracker_options_init(lungstream_registration_tracker_options* options) {
  if (options == nullptr) return;
  const RegistrationTracker::Options defaults;
  *options = {};
  options->struct_size = sizeof *options;
  options->history = static_cast<uint32_t>(defaults.history);
  options->max_hold_ns = defaults.max_hold_ns;
}

lungstream_result lungstream_registration_tracker_create(const lungstream_registration_tracker_options* options,
                                                         lungstream_registration_tracker** out) {
  return guarded([&] {
    if (out == nullptr) return null_argument("out");
    *out = nullptr;
    lungstream_registration_tracker_options o;
    if (const lungstream_result r = read_options_or_init(options, &o, lungstream_registration_tracker_options_init,
                                                         "lungstream_registration_tracker_options");
        r != LUNGSTREAM_OK)
      return r;
    if (o.history < 2 || o.history > 65536) return refuse("history must be in [2, 65536] poses");
    if (o.max_hold_ns < 0) return refuse("max_hold_ns must be >= 0");
    *out = new lungstream_registration_tracker{RegistrationTracker({o.history, o.max_hold_ns})};
    return LUNGSTREAM_OK;
  });
}

void lungstream_registration_tracker_free(lungstream_registration_tracker* tracker) { delete tracker; }

lungstream_result lungstream_registration_tracker_add_pose(lungstream_registration_tracker* tracker,
                                                           int64_t time_ns,
                                                           const lungstream_rigid_transform* marker_to_world) {
  return guarded([&] {
    if (tracker == nullptr) return null_argument("tracker");
    if (marker_to_world == nullptr) return null_argument("marker_to_world");
    const lungstream::sdk::Result<bool> added = tracker->tracker.add_pose({time_ns, from_c(*marker_to_world)});
    return added ? LUNGSTREAM_OK : fail(added.error());
  });
}

lungstream_result lungstream_registration_tracker_set_registration(lungstream_registration_tracker* tracker,
                                                                   const lungstream_rigid_transform* model_to_world,
                                                                   int64_t time_ns) {
  return guarded([&] {
    if (tracker == nullptr) return null_argument("tracker");
    if (model_to_world == nullptr) return null_argument("model_to_world");
    const RigidTransform t = from_c(*model_to_world);
    if (!lungstream::sdk::registration::is_similarity(t))
      return refuse("registration not set: model_to_world is not a finite proper rotation with a positive scale");
    const lungstream::sdk::Result<bool> set = tracker->tracker.set_registration(t, time_ns);
    return set ? LUNGSTREAM_OK : fail(set.error());
  });
}

lungstream_result lungstream_registration_tracker_model_to_world(const lungstream_registration_tracker* tracker,
                                                                 int64_t time_ns, lungstream_rigid_transform* out) {
  return guarded([&] {
    if (tracker == nullptr) return null_argument("tracker");
    if (out == nullptr) return null_argument("out");
    const lungstream::sdk::Result<RigidTransform> t = tracker->tracker.model_to_world(time_ns);
    if (!t) return fail(t.error());
    *out = to_c(*t);
    return LUNGSTREAM_OK;
  });
}

lungstream_result lungstream_registration_tracker_poses_rejected(const lungstream_registration_tracker* tracker,
                                                                 uint64_t* count) {
  return guarded([&] {
    if (tracker == nullptr) return null_argument("tracker");
    if (count == nullptr) return null_argument("count");
    *count = tracker->tracker.poses_rejected();
    return LUNGSTREAM_OK;
  });
}

}  // extern "C"
