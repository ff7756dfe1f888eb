#pragma once
// A small blocking client of `labseq serve` (the REPL's --connect mode, the tests): POSIX socket,
// optional TLS (OpenSSL), the length-prefixed JSON-RPC framing, notifications kept aside.
#include <cstdint>
#include <deque>
#include <string>

#include "runtime/server/protocol.hpp"

namespace labseq::server {

struct ClientTls {
  bool enabled = false;
  std::string caFile;      // verify the server against this CA / self-signed certificate
  bool verify = true;
};

class Client {
 public:
  Client() = default;
  ~Client();
  Client(const Client&) = delete;
  Client& operator=(const Client&) = delete;

  bool connect(const std::string& host, uint16_t port, std::string& why, const ClientTls& tls = {});
  void close();
  bool connected() const { return fd_ >= 0; }

  // Sends a request and waits for its response (notifications that arrive meanwhile are queued).
  // `response` is the whole message: check response.contains("error"). False on I/O error/timeout.
  bool call(const std::string& method, const json& params, json& response, std::string& why, double timeout = 30);
  // auth + (optionally) lock.acquire; false with why.
  bool login(const std::string& token, std::string& why, bool lock = false, double lockTimeout = 60);
  // The next message of any kind (a queued notification first).
  bool next(json& message, double timeout, std::string& why);
  bool sendRaw(const std::string& bytes, std::string& why);
  // Reads one frame's JSON; false on timeout / closed.
  bool readMessage(json& message, double timeout, std::string& why);
  std::deque<json>& notifications() { return notes_; }

 private:
  bool readSome(double timeout, std::string& why);
  int fd_ = -1;
  void* ssl_ = nullptr;      // SSL*
  void* sslCtx_ = nullptr;   // SSL_CTX*
  int64_t nextId_ = 1;
  FrameReader reader_{64u << 20};
  std::deque<json> notes_;
};

}  // namespace labseq::server
