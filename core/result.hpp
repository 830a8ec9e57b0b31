#pragma once
// A value or a validation error (core/ cannot use std::expected: it must build with libc++ 14).
#include <string>
#include <utility>
#include <variant>

namespace ph {

// A refusal that names the field, the offending value and the reason:
//   "<field>: <reason>, got <value>".
struct Error {
  std::string field;   // e.g. "tip.direction" or "base.point[1]"
  std::string value;   // the offending value as text
  std::string reason;  // e.g. "must be a non-zero vector"
  std::string message() const {
    std::string m = field.empty() ? reason : field + ": " + reason;
    if (!value.empty()) m += ", got " + value;
    return m;
  }
};

template <class T>
class Result {
 public:
  Result(T value) : v_(std::move(value)) {}          // NOLINT: implicit by design
  Result(Error error) : v_(std::move(error)) {}      // NOLINT
  bool ok() const { return v_.index() == 0; }
  explicit operator bool() const { return ok(); }
  const T& value() const& { return std::get<0>(v_); }
  T& value() & { return std::get<0>(v_); }
  T&& value() && { return std::get<0>(std::move(v_)); }
  const T& operator*() const& { return value(); }
  const T* operator->() const { return &value(); }
  const Error& error() const { return std::get<1>(v_); }

 private:
  std::variant<T, Error> v_;
};

}  // namespace ph
