#pragma once
// `labseq serve`'s SiLA 2 server (docs/sila.md): gRPC over HTTP/2 (TLS unless --plain) in front of
// the same runtime loop and the same control lock as the JSON-RPC server (runtime/control), so no
// policy is written twice. Features: SiLAService, LockController, SimulationController,
// CancelController, PauseController (the standard's), FunctionRunner, StateMachineService,
// EmergencyStopController and LabActions (labseq's). gRPC's callback threads serve the calls; one
// thread of this server reads the loop's events (its own channel) and answers, streams and notifies.
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <string>

namespace labseq::control {
class Engine;
}

namespace labseq::sila {

struct SilaOptions {
  std::string address = "127.0.0.1";
  uint16_t port = 50052;              // 0 = any free port (see SilaServer::port())
  bool plain = false;                 // insecure channel (development only; logged as a warning)
  std::string certPem, keyPem;        // TLS: the certificate chain and key (PEM text)
  std::filesystem::path identityFile; // the server UUID and name, kept across restarts
  std::string serverName = "labseq robot";
  std::string description = "labseq: a mobile lab robot running the lab's sequence scripts";
  std::string version = "0.1.0";
  std::string vendorUrl = "https://www.sila-standard.org";
  bool simulated = true;              // the robot is the simulated lab (SimulationController)
  std::function<void(const std::string&)> log;  // one line per event worth logging
};

class SilaServer {
 public:
  SilaServer(SilaOptions options, control::Engine& engine);
  ~SilaServer();
  // Reads (or creates) the identity, binds and serves. False with `why`.
  bool start(std::string& why);
  void stop();
  uint16_t port() const;
  const std::string& serverUuid() const;
  const std::string& serverName() const;

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace labseq::sila
