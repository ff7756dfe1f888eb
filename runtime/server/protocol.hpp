#pragma once
// The wire protocol of `labseq serve` (docs/server.md): JSON-RPC 2.0 messages, each framed by a
// 4-byte big-endian length prefix (the byte count of the UTF-8 JSON text that follows).
// Everything here is pure (no I/O), so that the fuzz harness can drive it directly.
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "runtime/control/errors.hpp"

namespace labseq::server {

using control::json;
// The loop's error codes and error (runtime/control/errors.hpp) are this protocol's.
namespace code = control::code;
using control::RpcError;

inline constexpr std::size_t kDefaultMaxFrame = 1u << 20;  // 1 MiB of JSON per message

// Splits a byte stream into frames. feed() consumes what it can; next() yields complete frames.
// Once the buffer is empty again, a buffer grown past kKeptCapacity by a large frame is given back.
class FrameReader {
 public:
  static constexpr std::size_t kKeptCapacity = 64u << 10;
  explicit FrameReader(std::size_t maxFrame = kDefaultMaxFrame) : max_(maxFrame) {}
  enum class Result { Frame, NeedMore, TooLarge, Empty };
  // Appends bytes to the internal buffer.
  void feed(const char* data, std::size_t n) { buf_.append(data, n); }
  // Frame: `out` holds one message. TooLarge/Empty: the stream cannot continue (the announced
  // length is over the limit or zero); the connection is closed after the error reply.
  Result next(std::string& out);
  // The largest frame accepted from now on (the server raises it after auth).
  void setLimit(std::size_t maxFrame) { max_ = maxFrame; }
  std::size_t limit() const { return max_; }
  // Bytes of a frame not yet complete (0 between frames).
  std::size_t buffered() const { return buf_.size() - pos_; }
  std::size_t capacity() const { return buf_.capacity(); }
  uint32_t announced() const { return announced_; }

 private:
  void compact();
  std::size_t max_;
  std::string buf_;
  std::size_t pos_ = 0;
  uint32_t announced_ = 0;
};

// A frame for `payload`: 4 length bytes, then the text.
std::string frame(std::string_view payload);

struct Request {
  json id;              // null for a notification (no reply) -- see `notification`
  bool notification = false;
  std::string method;
  json params;          // object (possibly empty); positional arrays are refused
};

// Parses one message. False with `err` filled (and `id` set when the request's id could be read).
bool parseRequest(std::string_view text, Request& out, RpcError& err, json& id);

std::string makeResult(const json& id, json result);
std::string makeError(const json& id, const RpcError& err);
std::string makeNotification(std::string_view method, json params);

// Typed parameter access: false with `err` = InvalidParams naming the parameter.
bool paramString(const json& params, const char* name, std::string& out, RpcError& err, bool required = true);
bool paramNumber(const json& params, const char* name, double& out, RpcError& err, bool required = true);
bool paramInt(const json& params, const char* name, int64_t& out, RpcError& err, bool required = true);
bool paramBool(const json& params, const char* name, bool& out, RpcError& err, bool required = true);
bool paramStrings(const json& params, const char* name, std::vector<std::string>& out, RpcError& err, bool required = true);

// Constant-time comparison of secrets (time depends only on the lengths).
bool secretEquals(std::string_view a, std::string_view b);

}  // namespace labseq::server
