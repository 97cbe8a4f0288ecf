// The struct_size rule of the C API: a caller compiled against an older
// header passes a smaller struct, one compiled against a newer header a
// larger one. The library reads and writes only the fields both know;
// unknown trailing fields of an input must be zero (unset), as Linux's
// copy_struct_from_user demands, so a caller never silently loses a setting.
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstring>

#include "lungstream/sdk/lungstream_sdk.h"

namespace lungstream::sdk {

// The size each struct had in SDK 0.2, the first version with struct_size:
// the smallest struct_size ever valid. These stay as they are when fields
// are added at the end.
template <class T>
struct FirstSize;
#define LUNGSTREAM_FIRST_SIZE(T, last) \
  template <>                          \
  struct FirstSize<T> {                \
    static constexpr std::size_t value = offsetof(T, last) + sizeof(T::last); \
  }
LUNGSTREAM_FIRST_SIZE(lungstream_client_options, reorder_wait_ms);
LUNGSTREAM_FIRST_SIZE(lungstream_discovery_options, max_streams);
LUNGSTREAM_FIRST_SIZE(lungstream_frame_info, positions_mm);
LUNGSTREAM_FIRST_SIZE(lungstream_stream_info, generation);
LUNGSTREAM_FIRST_SIZE(lungstream_fiducial, position_mm);
LUNGSTREAM_FIRST_SIZE(lungstream_stats, stale_periods);
LUNGSTREAM_FIRST_SIZE(lungstream_clock_estimate, replies_refused);
LUNGSTREAM_FIRST_SIZE(lungstream_sample_target, normal_capacity);
LUNGSTREAM_FIRST_SIZE(lungstream_sample_result, reserved);
LUNGSTREAM_FIRST_SIZE(lungstream_presentation_stats, refused_samples);
// Added in 0.5.
LUNGSTREAM_FIRST_SIZE(lungstream_registration_options, outlier_min_mm);
LUNGSTREAM_FIRST_SIZE(lungstream_registration_info, outlier_count);
LUNGSTREAM_FIRST_SIZE(lungstream_fiducial_residual, leave_one_out_mm);
LUNGSTREAM_FIRST_SIZE(lungstream_registration_status, reserved);
LUNGSTREAM_FIRST_SIZE(lungstream_registration_tracker_options, max_hold_ns);
#undef LUNGSTREAM_FIRST_SIZE

// No tail padding: a field added later can never hide in it, so each
// version's struct_size differs (a field that would leave padding needs a
// neighbour or an explicit reserved field). `last` is each struct's newest
// field.
#define LUNGSTREAM_ENDS_AT(T, last) \
  static_assert(sizeof(T) == offsetof(T, last) + sizeof(T::last), #T " has tail padding")
LUNGSTREAM_ENDS_AT(lungstream_client_options, frame_history);
LUNGSTREAM_ENDS_AT(lungstream_discovery_options, security_dir);
LUNGSTREAM_ENDS_AT(lungstream_frame_info, reserved);
LUNGSTREAM_ENDS_AT(lungstream_stream_info, generation);
LUNGSTREAM_ENDS_AT(lungstream_fiducial, position_mm);
LUNGSTREAM_ENDS_AT(lungstream_state_event, reserved);
LUNGSTREAM_ENDS_AT(lungstream_stats, keys_refused);
LUNGSTREAM_ENDS_AT(lungstream_clock_estimate, replies_refused);
LUNGSTREAM_ENDS_AT(lungstream_sample_target, model_to_world);
LUNGSTREAM_ENDS_AT(lungstream_sample_result, reserved);
LUNGSTREAM_ENDS_AT(lungstream_presentation_stats, refused_samples);
LUNGSTREAM_ENDS_AT(lungstream_registration_options, outlier_min_mm);
LUNGSTREAM_ENDS_AT(lungstream_registration_info, outlier_count);
LUNGSTREAM_ENDS_AT(lungstream_fiducial_residual, leave_one_out_mm);
LUNGSTREAM_ENDS_AT(lungstream_registration_status, reserved);
LUNGSTREAM_ENDS_AT(lungstream_registration_tracker_options, max_hold_ns);
#undef LUNGSTREAM_ENDS_AT

// Reads the caller's struct into *out (which holds the defaults). False when
// struct_size is too small, or names fields this library does not know that
// are set.
template <class T>
bool copy_in(const T* in, T* out) {
  const std::size_t size = in->struct_size;
  if (size < FirstSize<T>::value) return false;
  const auto* bytes = reinterpret_cast<const unsigned char*>(in);
  for (std::size_t i = sizeof(T); i < size; ++i)
    if (bytes[i] != 0) return false;
  std::memcpy(static_cast<void*>(out), in, std::min(size, sizeof(T)));
  out->struct_size = sizeof(T);
  return true;
}

// Writes the fields of `full` that fit the caller's struct_size, and sets
// struct_size to what was written (a newer caller sees which of its fields
// this library did not fill). False when struct_size is too small.
template <class T>
bool copy_out(const T& full, T* out) {
  const std::size_t size = out->struct_size;
  if (size < FirstSize<T>::value) return false;
  const std::size_t written = std::min(size, sizeof(T));
  std::memcpy(static_cast<void*>(out), &full, written);
  out->struct_size = static_cast<std::uint32_t>(written);
  return true;
}

}  // namespace lungstream::sdk
