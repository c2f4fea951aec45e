// Result<T>: a value or an error message. Bad user input is an expected outcome in aplod
// (STYLE.md, Errors): functions that read user files return a Result, the CLI prints the
// message ("file: what is wrong") and exits non-zero.
#pragma once

#include <string>
#include <utility>
#include <variant>

namespace aplod {

struct Error {
  std::string message;
};

// "path: message", the form every file error takes.
inline Error fileError(const std::string& path, const std::string& message) { return Error{path + ": " + message}; }

template <class T>
class [[nodiscard]] Result {
 public:
  Result(T value) : state_(std::move(value)) {}      // NOLINT(google-explicit-constructor)
  Result(Error error) : state_(std::move(error)) {}  // NOLINT(google-explicit-constructor)

  bool ok() const { return state_.index() == 0; }
  explicit operator bool() const { return ok(); }

  T& value() & { return std::get<0>(state_); }
  const T& value() const& { return std::get<0>(state_); }
  T&& value() && { return std::get<0>(std::move(state_)); }
  const Error& error() const { return std::get<1>(state_); }

 private:
  std::variant<T, Error> state_;
};

template <>
class [[nodiscard]] Result<void> {
 public:
  Result() = default;
  Result(Error error) : error_(std::move(error)), ok_(false) {}  // NOLINT(google-explicit-constructor)

  bool ok() const { return ok_; }
  explicit operator bool() const { return ok_; }
  const Error& error() const { return error_; }

 private:
  Error error_;
  bool ok_ = true;
};

}  // namespace aplod
