// The one value-or-error return of the whole project (docs/CONVENTIONS.md): failures are values,
// no exceptions on the realtime paths. Layer 0: includes nothing else of the project.
#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <variant>

namespace labseq {

// What kind of failure an Error is; the message says what and why.
enum class ErrorCode : uint8_t {
  Invalid,         // bad input (argument, name, schema, condition, file text): the caller's mistake
  Refused,         // valid but not possible now: REQUIRES false, busy, out of reach, beyond a limit
  NotActive,       // complete/fail/abort of an invocation that is not running
  Io,              // a file, socket or device cannot be opened, read or written
  Corrupt,         // the file is not a (sound) labseq journal
  SchemaMismatch,  // the journal was written for a different attribute set
  InUse,           // another process holds the journal or wrote to it behind our back
  Fault,           // a device misbehaves: stale sensor frames, a camera that delivers none
  NotFound,        // what vision looked for is not in the image (or not unambiguously)
};

struct Error {
  ErrorCode code;
  std::string message;
};

// A value or an Error.
template <class T = void>
class [[nodiscard]] Result {
 public:
  Result(T value) : v_(std::move(value)) {}      // NOLINT(google-explicit-constructor)
  Result(Error error) : v_(std::move(error)) {}  // NOLINT(google-explicit-constructor)

  bool ok() const { return v_.index() == 0; }
  explicit operator bool() const { return ok(); }
  T& value() & { return std::get<0>(v_); }
  const T& value() const& { return std::get<0>(v_); }
  T value() && { return std::move(std::get<0>(v_)); }  // safe on temporaries, e.g. in range-for
  T* operator->() { return &std::get<0>(v_); }
  const T* operator->() const { return &std::get<0>(v_); }
  T& operator*() { return std::get<0>(v_); }
  const T& operator*() const { return std::get<0>(v_); }
  const Error& error() const { return std::get<1>(v_); }  // only when !ok()

 private:
  std::variant<T, Error> v_;
};

// Success (`return {};`) or an Error.
template <>
class [[nodiscard]] Result<void> {
 public:
  Result() = default;
  Result(Error error) : error_(std::move(error)), ok_(false) {}  // NOLINT(google-explicit-constructor)

  bool ok() const { return ok_; }
  explicit operator bool() const { return ok_; }
  const Error& error() const { return error_; }  // only when !ok()

 private:
  Error error_{ErrorCode::Invalid, {}};
  bool ok_ = true;
};

}  // namespace labseq
