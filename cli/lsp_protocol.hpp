#pragma once
// JSON-RPC 2.0 messages with the Language Server Protocol's framing: a header block
// ("Content-Length: N", optionally "Content-Type: ...", each line ending in \r\n, then an empty
// line) followed by N bytes of UTF-8 JSON.
#include <nlohmann/json.hpp>
#include <string>

namespace labseq::cli::lsp {

using json = nlohmann::json;

class MessageReader {
 public:
  explicit MessageReader(int fd) : fd_(fd) {}

  enum class Status { Message, Timeout, Closed, Malformed };
  // Waits up to timeoutMs (-1: forever) for one whole message. Malformed: the header or the JSON is
  // bad (`why` says which and how); the message is skipped and the stream goes on after it.
  Status next(json& out, int timeoutMs, std::string& why);

 private:
  // A complete message in buf_: its body's start and length.
  bool framed(std::size_t& bodyStart, std::size_t& bodyLength, std::string& why, bool& malformed);

  int fd_;
  std::string buf_;
};

// Writes one framed message; false if the peer is gone.
bool writeMessage(int fd, const json& message);

// Error codes of JSON-RPC 2.0 and the LSP.
inline constexpr int kParseError = -32700;
inline constexpr int kInvalidRequest = -32600;
inline constexpr int kMethodNotFound = -32601;
inline constexpr int kInvalidParams = -32602;
inline constexpr int kServerNotInitialized = -32002;
inline constexpr int kRequestFailed = -32803;

}  // namespace labseq::cli::lsp
