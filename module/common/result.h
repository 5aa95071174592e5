#pragma once
// Result<T>: a value or an error message, for expected failures (bad input, degenerate data,
// no path). Programmer errors are assertions; exceptions stop at one boundary (a tool's main,
// a protocol handler) where they become clear messages.

#include <cassert>
#include <optional>
#include <string>
#include <utility>

namespace holonav {

struct Error {
  std::string message;
};

template <class T>
class Result {
 public:
  Result(T value) : value_(std::move(value)) {}      // NOLINT: implicit on purpose
  Result(Error error) : error_(std::move(error)) {}  // NOLINT: implicit on purpose

  bool ok() const { return value_.has_value(); }
  explicit operator bool() const { return ok(); }

  const T& value() const& {
    assert(ok());
    return *value_;
  }
  T& value() & {
    assert(ok());
    return *value_;
  }
  T&& value() && {
    assert(ok());
    return std::move(*value_);
  }
  const T& operator*() const& { return value(); }
  const T* operator->() const { return &value(); }
  T* operator->() { return &value(); }

  /// The error message; empty when ok().
  const std::string& error() const {
    static const std::string kNone;
    return error_ ? error_->message : kNone;
  }

 private:
  std::optional<T> value_;
  std::optional<Error> error_;
};

/// A Result that carries no value: success or an error message.
struct Status {
  static Status Ok() { return Status{}; }
  static Status Failure(std::string message) { return Status{false, std::move(message)}; }
  bool ok = true;
  std::string message;
};

}  // namespace holonav
