// lungstream::sdk::Result: a value or an Error, the return type of every SDK
// call that can fail. Self-contained and C++17, so a headset toolchain can
// include it.
#pragma once

#include <string>
#include <utility>
#include <variant>

namespace lungstream::sdk {

enum class ErrorCode {
  invalid_argument,  // a bad option or argument
  io,                // DDS could not join the domain or create an endpoint
  internal,          // a broken invariant inside the SDK
  no_data,           // nothing to answer with yet (no frame)
};

struct Error {
  ErrorCode code = ErrorCode::internal;
  std::string message;  // one line
};

template <class T>
class [[nodiscard]] Result {
 public:
  Result(T value) : state_(std::move(value)) {}        // NOLINT: implicit by design
  Result(Error error) : state_(std::move(error)) {}    // NOLINT

  bool ok() const { return state_.index() == 0; }
  explicit operator bool() const { return ok(); }

  // Precondition: ok() (value) or !ok() (error); std::bad_variant_access otherwise.
  T& value() & { return std::get<0>(state_); }
  const T& value() const& { return std::get<0>(state_); }
  T&& value() && { return std::get<0>(std::move(state_)); }
  const Error& error() const { return std::get<1>(state_); }

  T* operator->() { return &value(); }
  const T* operator->() const { return &value(); }
  T& operator*() & { return value(); }
  const T& operator*() const& { return value(); }

 private:
  std::variant<T, Error> state_;
};

}  // namespace lungstream::sdk
