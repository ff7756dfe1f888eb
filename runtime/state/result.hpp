// Value-returned errors for the state library (no exceptions cross its API).
#pragma once

#include <string>
#include <utility>
#include <variant>

namespace labseq::state {

enum class ErrorCode {
  invalid,          // bad schema, bad condition, bad argument (caller's mistake)
  refused,          // REQUIRES does not hold against the live state
  notActive,       // complete/fail/abort of an invocation that is not running
  io,               // the journal file cannot be opened, read or written
  corrupt,          // the file is not a (sound) labseq journal
  schemaMismatch,  // the journal was written for a different attribute set
  inUse,           // another process wrote to the journal behind our back
};

struct Error {
  ErrorCode code;
  std::string message;
};

template <class T>
class [[nodiscard]] Result {
 public:
  Result(T value) : v_(std::move(value)) {}  // NOLINT(google-explicit-constructor)
  Result(Error error) : v_(std::move(error)) {}  // NOLINT(google-explicit-constructor)

  bool ok() const { return v_.index() == 0; }
  explicit operator bool() const { return ok(); }
  T& value() & { return std::get<0>(v_); }
  const T& value() const& { return std::get<0>(v_); }
  T value() && { return std::move(std::get<0>(v_)); }  // safe on temporaries, e.g. in range-for
  T* operator->() { return &std::get<0>(v_); }
  const T* operator->() const { return &std::get<0>(v_); }
  T& operator*() { return std::get<0>(v_); }
  const Error& error() const { return std::get<1>(v_); }

 private:
  std::variant<T, Error> v_;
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
  Error error_{ErrorCode::invalid, {}};
  bool ok_ = true;
};

}  // namespace labseq::state
