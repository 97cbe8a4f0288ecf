// Result<T>: the value of an operation that can fail on bad input, or the
// reason it failed. Expected failures (a bad parameter, a corrupt file, a
// malformed message) travel as a Result; broken invariants throw.
#pragma once

#include <string>
#include <utility>
#include <variant>

namespace lungstream {

// What went wrong, in one line that names the input and the problem.
struct Error {
  enum class Code {
    invalid_argument,  // a parameter outside its meaningful range
    io,                // a file could not be read or written
    parse,             // input that does not follow its format
    unsupported,       // a valid request this build cannot serve
  };
  Code code;
  std::string message;
};

inline Error invalid_argument(std::string message) {
  return {Error::Code::invalid_argument, std::move(message)};
}
inline Error io_error(std::string message) { return {Error::Code::io, std::move(message)}; }
inline Error parse_error(std::string message) { return {Error::Code::parse, std::move(message)}; }

template <typename T>
class [[nodiscard]] Result {
 public:
  Result(T value) : state_(std::move(value)) {}      // NOLINT: implicit by design
  Result(Error error) : state_(std::move(error)) {}  // NOLINT: implicit by design

  bool ok() const { return std::holds_alternative<T>(state_); }
  explicit operator bool() const { return ok(); }

  // Precondition: ok().
  T& value() & { return std::get<T>(state_); }
  const T& value() const& { return std::get<T>(state_); }
  T&& value() && { return std::get<T>(std::move(state_)); }
  T* operator->() { return &value(); }
  const T* operator->() const { return &value(); }
  T& operator*() & { return value(); }
  const T& operator*() const& { return value(); }

  // Precondition: !ok().
  const Error& error() const { return std::get<Error>(state_); }

 private:
  std::variant<T, Error> state_;
};

// For operations that return nothing but may fail.
struct Ok {};
using Status = Result<Ok>;

}  // namespace lungstream
