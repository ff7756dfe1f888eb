#pragma once
// The wire protocol of `labseq serve` (docs/server.md): JSON-RPC 2.0 messages, each framed by a
// 4-byte big-endian length prefix (the byte count of the UTF-8 JSON text that follows).
// Everything here is pure (no I/O), so that the fuzz harness can drive it directly.
#include <cstddef>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace labseq::server {

using json = nlohmann::json;

inline constexpr std::size_t kDefaultMaxFrame = 1u << 20;  // 1 MiB of JSON per message

// Error codes: JSON-RPC 2.0's own, and ours in its implementation-defined range -32000..-32099.
namespace code {
inline constexpr int kParseError = -32700;
inline constexpr int kInvalidRequest = -32600;
inline constexpr int kMethodNotFound = -32601;
inline constexpr int kInvalidParams = -32602;
inline constexpr int kInternal = -32603;
inline constexpr int kUnauthenticated = -32001;  // authenticate first / wrong token
inline constexpr int kLockRequired = -32002;     // the call needs the control lock; data.holder
inline constexpr int kBusy = -32003;             // a function is running (one at a time)
inline constexpr int kStateRefused = -32004;     // REQUIRES failed: data.function, data.failures[attribute,value,required]
inline constexpr int kCheckRefused = -32005;     // the checker refused: data.diagnostics
inline constexpr int kDeviceFault = -32006;      // a command failed: data.device, data.command, data.file, data.line
inline constexpr int kEmergencyStop = -32007;    // the emergency stop is latched: reset it first
inline constexpr int kNoSuchFunction = -32008;
inline constexpr int kNoSuchExecution = -32009;
inline constexpr int kFrameTooLarge = -32010;
inline constexpr int kOverloaded = -32011;       // the loop's command queue is full: retry
inline constexpr int kAborted = -32012;          // the execution was aborted (by abort or emergency stop)
inline constexpr int kExecutionFailed = -32013;  // failed for another reason (runaway, journal I/O)
inline constexpr int kInterrupted = -32014;      // the server stopped while it ran (found in the journal at restart)
inline constexpr int kNotRunning = -32015;       // pause/resume/abort without an execution
inline constexpr int kOperatorOnly = -32016;     // an operator action: the state machine cannot vouch for it (docs/host.md)
}  // namespace code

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

struct RpcError {
  int code = 0;
  std::string message;
  json data;  // null if none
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
