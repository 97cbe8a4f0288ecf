// What the C API's translation units share: the client handle, errors as
// codes plus a per-thread message, the exception guard, and the struct_size
// copies of options and outputs.
#pragma once

#include <cstdio>
#include <exception>
#include <memory>
#include <new>

#include "lungstream/sdk/client.h"
#include "lungstream/sdk/lungstream_sdk.h"
#include "lungstream/sdk/registration.h"
#include "struct_size.h"

struct lungstream_client {
  std::unique_ptr<lungstream::sdk::Client> client;
};

namespace lungstream::sdk::c_api {

// A fixed buffer: recording an out-of-memory error must not allocate.
inline thread_local char last_error[512] = "";

inline lungstream_result fail(lungstream_result code, const char* message) noexcept {
  std::snprintf(last_error, sizeof last_error, "%s", message);
  return code;
}

inline lungstream_result fail(const Error& e) noexcept {
  const lungstream_result code = e.code == ErrorCode::io                 ? LUNGSTREAM_ERROR_IO
                                 : e.code == ErrorCode::invalid_argument ? LUNGSTREAM_ERROR_INVALID_ARGUMENT
                                 : e.code == ErrorCode::no_data          ? LUNGSTREAM_ERROR_NO_DATA
                                                                         : LUNGSTREAM_ERROR_INTERNAL;
  return fail(code, e.message.c_str());
}

// Runs body; whatever it throws becomes a code and a message.
template <class Body>
lungstream_result guarded(Body&& body) noexcept {
  try {
    return body();
  } catch (const std::bad_alloc&) {
    return fail(LUNGSTREAM_ERROR_OUT_OF_MEMORY, "out of memory");
  } catch (const std::exception& e) {
    return fail(LUNGSTREAM_ERROR_INTERNAL, e.what());
  } catch (...) {
    return fail(LUNGSTREAM_ERROR_INTERNAL, "an unknown C++ exception inside the SDK");
  }
}

inline lungstream_result null_argument(const char* name) {
  char message[128];
  std::snprintf(message, sizeof message, "%s is NULL", name);
  return fail(LUNGSTREAM_ERROR_INVALID_ARGUMENT, message);
}

inline RigidTransform from_c(const lungstream_rigid_transform& c) {
  RigidTransform t;
  for (std::size_t i = 0; i < 3; ++i) {
    for (std::size_t j = 0; j < 3; ++j) t.rotation[i][j] = c.rotation[3 * i + j];
    t.translation_mm[i] = c.translation_mm[i];
  }
  t.scale = c.scale;
  return t;
}

// The caller's options over the defaults in *out (NULL: the defaults).
template <class Options>
lungstream_result read_options(const Options* in, Options* out, const char* name) {
  if (in == nullptr || copy_in(in, out)) return LUNGSTREAM_OK;
  char message[160];
  std::snprintf(message, sizeof message,
                "%s: struct_size %u unknown to this library (set it with %s_init)", name,
                static_cast<unsigned>(in->struct_size), name);
  return fail(LUNGSTREAM_ERROR_STRUCT_SIZE, message);
}

// The same over the defaults init writes.
template <class Options>
lungstream_result read_options_or_init(const Options* in, Options* out, void (*init)(Options*), const char* name) {
  init(out);
  return read_options(in, out, name);
}

template <class Out>
lungstream_result give(const Out& full, Out* out, const char* name) {
  if (copy_out(full, out)) return LUNGSTREAM_OK;
  char message[128];
  std::snprintf(message, sizeof message, "%s: struct_size %u is smaller than any version's", name,
                static_cast<unsigned>(out->struct_size));
  return fail(LUNGSTREAM_ERROR_STRUCT_SIZE, message);
}

}  // namespace lungstream::sdk::c_api
