#pragma once
// `labseq serve`: JSON-RPC 2.0 over TCP (or TLS) in front of the runtime loop (docs/server.md).
// One network thread runs every connection (Asio, standalone); lint and journal reads run on a worker thread;
// the loop (control::Engine, below every transport) is reached only through its lock-free rings, and
// its control lock is the one the SiLA 2 server shares.
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "runtime/vm/builtin.hpp"
#include "runtime/server/protocol.hpp"
#include "runtime/state/record.hpp"

namespace labseq::control {
class Engine;
}

namespace labseq::server {

struct ServerOptions {
  std::string address = "127.0.0.1";   // loopback unless configured
  uint16_t port = 7878;                 // 0 = any free port (see Server::port())
  bool plain = false;                   // plain TCP: only when explicitly asked for (logged warning)
  std::string certFile, keyFile;        // TLS: PEM certificate chain and private key (the operator's)
  std::string token;                    // the access token every connection presents first
  std::size_t maxFrame = kDefaultMaxFrame;
  double lockTimeout = 60;              // s without a call from the holder before the lock lapses (default)
  double lockMaxTimeout = 3600;
  std::size_t maxClients = 128;         // authenticated connections at a time
  // Connections that have not authenticated yet have a pool of their own, so that they never take
  // an authenticated client's slot; when it is full the oldest of them is dropped. Large enough to
  // hold an attacker's idle sockets without churn (each costs ~3 KiB, ~40 KiB with TLS); lowered
  // at start to fit the descriptor limit (RLIMIT_NOFILE).
  std::size_t maxUnauthenticated = 1024;
  std::size_t maxPreAuthFrame = 4096;   // largest frame before auth (an auth request is ~100 bytes)
  double handshakeTimeout = 5;          // s for the TLS handshake
  double authTimeout = 10;              // s from the connection to a successful auth (TLS included)
  double frameTimeout = 10;             // s from a frame's first byte to its last
  std::size_t maxQueuedBytes = 8u << 20;  // per connection; a client that does not read is dropped
  std::vector<std::string> roots;       // the script database (for lint)
  std::function<void(const std::string&)> log;  // one line per event worth logging (stderr by default)
};

class Server {
 public:
  Server(ServerOptions options, control::Engine& engine, const vm::BuiltinTable& builtins);
  ~Server();
  // Binds and listens, then serves on its own thread. False with `why` (address in use, bad cert).
  bool start(std::string& why);
  void stop();
  uint16_t port() const;

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

// Whether `path` names a .seq file of the database: a file root itself or a file below a folder
// root, after resolving ".", ".." and symbolic links. False with `why`.
bool insideRoots(const std::vector<std::string>& roots, const std::string& path, std::string& why);

// The journal records as the `journal` method answers them.
json journalJson(const std::vector<state::Record>& rows);

// Lints `source` against the database `roots` (replacing the file `replaces` if given) and returns
// the diagnostics JSON of `labseq lint --format json` plus "ok" ("ok": false and "error" when
// `replaces` is not inside the roots). Used by the lint method; pure.
json lintSource(const std::vector<std::string>& roots, const vm::BuiltinTable& builtins, const std::string& source,
                const std::string& replaces);

}  // namespace labseq::server
