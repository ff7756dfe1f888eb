// labseq serve: the robot as a server for the process-control system (paper, section V).
// JSON-RPC 2.0 over TLS (or plain TCP when asked for), token authentication, and SiLA 2 (gRPC) beside
// it, both over the one runtime loop and its one control lock; see docs/server.md and docs/sila.md.
// The robot is the simulated lab until a real Robot is linked in.
#include <csignal>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <pthread.h>
#include <sstream>

#include "cli/commands.hpp"
#include "devices/lab/robot_setup.hpp"
#include "devices/lab/sim_robot.hpp"
#include "runtime/server/auth.hpp"
#include "runtime/server/local.hpp"
#include "runtime/server/server.hpp"
#include "runtime/sila/discovery/certificate.hpp"
#include "runtime/sila/discovery/discovery.hpp"
#include "runtime/sila/server_identity.hpp"
#include "runtime/sila/sila_server.hpp"

namespace labseq::server {

std::unique_ptr<LocalLab> openLocalLab(const LocalOptions& o, std::string& why) {
  auto lab = std::make_unique<LocalLab>();
  lab::LabOptions lo;
  lo.seed = o.seed;
  lo.faultSeed = o.faultSeed;
  if (!o.fault.empty() && !lab::parseFault(o.fault, lo.fault)) {
    why = "unknown fault '" + o.fault + "'";
    return nullptr;
  }
  // One robot poll per tick advances the simulated lab by tick x speed seconds (unpaced: 2 s).
  lo.chunk = o.tick > 0 ? o.tick * o.speed : 2.0;
  if (!o.robotFile.empty())
    if (auto st = lab::applyRobotFile(o.robotFile, lo); !st) {
      why = st.error().message;
      return nullptr;
    }
  // A real device runs on the wall clock: the simulated rest of the robot must keep its pace.
  if (robot::anyDriver(lo.backends) && (o.tick <= 0 || o.speed != 1)) {
    why = "robot file " + o.robotFile + " names drivers (" + robot::describeDrivers(lo.backends) +
          "): they run in real time, so run with --speed 1 and a --tick above 0";
    return nullptr;
  }
  // Where the tubes stand: --inventory FILE, else the last inventory record of the journal this
  // host reopens, else the robot file's (docs/robot.md, "The inventory"). Read before anything starts.
  lab::InventorySources sources{o.inventoryFile, o.journal, o.createJournal, o.roots};
  auto source = lab::chooseInventory(sources, lo);
  if (!source) {
    why = source.error().message;
    return nullptr;
  }
  lab->inventorySource = std::move(*source);
  auto robot = std::make_shared<lab::SimRobot>(lo);
  lab->robotOwner = robot;
  control::EngineOptions eo;
  eo.runtime.roots = o.roots;
  eo.runtime.journal = o.journal;
  eo.runtime.createJournal = o.createJournal;
  eo.runtime.keepLastGood = o.keepLastGood;
  eo.runtime.scratchDir = o.scratchDir;
  eo.tick = o.tick;
  eo.realtimePriority = o.realtimePriority;
  lab->engine = std::make_unique<control::Engine>(std::move(eo), robot->robot(), robot->robot());
  if (!lab->engine->open(why)) return nullptr;
  lab->description = "simulated lab (seed " + std::to_string(o.seed) + ", " +
                     (o.tick > 0 ? std::to_string(o.speed).substr(0, std::to_string(o.speed).find('.') + 2) + "x real time" : std::string("unpaced")) +
                     (robot::anyDriver(lo.backends) ? "; drivers: " + robot::describeDrivers(lo.backends) : std::string()) + ")";
  return lab;
}

}  // namespace labseq::server

namespace labseq::cli {

namespace {
bool readText(const std::string& path, std::string& out, std::string& why) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  if (!in) {
    why = "cannot read '" + path + "'";
    return false;
  }
  out = s.str();
  return true;
}

// The TLS material of both transports: the operator's files, or the self-signed pair kept beside
// the journal (generated at the first start; its UUID is the SiLA server's).
bool tlsMaterial(server::ServerOptions& net, sila::SilaOptions& so, bool& selfSigned, std::string& why) {
  if (net.plain) return true;
  if (net.certFile.empty() != net.keyFile.empty()) {
    why = "--tls-cert and --tls-key go together";
    return false;
  }
  if (net.certFile.empty()) {
    sila::ServerIdentity id;
    if (!sila::loadOrCreateIdentity(so.identityFile, so.serverName, id, why)) return false;
    const std::filesystem::path dir = std::filesystem::absolute(so.identityFile).parent_path();
    if (!sila::loadOrCreateSelfSigned(dir, id.uuid, so.certPem, so.keyPem, why)) return false;
    net.certFile = (dir / sila::kCertificateFile).string();
    net.keyFile = (dir / sila::kKeyFile).string();
    selfSigned = true;
    return true;
  }
  return readText(net.certFile, so.certPem, why) && readText(net.keyFile, so.keyPem, why);
}
}  // namespace

void addServe(CLI::App& app, int& exitCode) {
  struct Options {
    server::LocalOptions local;
    server::ServerOptions net;
    std::string tokenFile;
    sila::SilaOptions sila;
    bool noSila = false;
  };
  auto o = std::make_shared<Options>();
  o->local.journal = defaultJournal();
  CLI::App* sub = app.add_subcommand("serve", "Serve the robot's functions over the network (JSON-RPC 2.0; docs/server.md)");
  sub->add_option("--db", o->local.roots, "Script database roots (default: scripts stdlib)");
  sub->add_option("--robot", o->local.robotFile, "The robot file: each backend sim or a driver, the map, the models, the inventory (docs/robot.md; default: the simulated lab)");
  sub->add_option("--journal", o->local.journal, "The state journal (default: $LABSEQ_JOURNAL or ./labseq.journal)");
  sub->add_option("--inventory", o->local.inventoryFile,
                  "What the lab holds now (docs/robot.md; default: the journal's last inventory record, else the robot file's, else the built-in lab)");
  sub->add_option("--address", o->net.address, "Address to listen on (default 127.0.0.1, loopback)");
  sub->add_option("--port", o->net.port, "TCP port (default 7878; 0 = any free port, printed)");
  sub->add_option("--token-file", o->tokenFile, "Access token file, created 0600 at the first start (default: <journal>.token)");
  sub->add_option("--tls-cert", o->net.certFile, "TLS certificate chain (PEM) provided by the operator");
  sub->add_option("--tls-key", o->net.keyFile, "TLS private key (PEM)");
  sub->add_flag("--plain", o->net.plain, "Plain TCP without TLS, and SiLA 2 over an insecure channel (logged as a warning)");
  sub->add_option("--sila-port", o->sila.port, "SiLA 2 (gRPC) port (default 50052; 0 = any free port, printed)");
  sub->add_flag("--no-sila", o->noSila, "Serve JSON-RPC only, without SiLA 2");
  sub->add_option("--lock-timeout", o->net.lockTimeout, "Default control-lock timeout in s without a call (default 60)");
  sub->add_option("--max-frame", o->net.maxFrame, "Largest accepted message in bytes (default 1 MiB)");
  sub->add_option("--max-clients", o->net.maxClients, "Most connections at a time (default 128)");
  sub->add_option("--tick", o->local.tick, "Loop period in s: one robot poll per tick (default 0.01; 0 = unpaced)");
  sub->add_option("--speed", o->local.speed, "Simulated lab: simulated seconds per wall-clock second (default 1)");
  sub->add_option("--seed", o->local.seed, "Simulated lab: sensor noise seed");
  sub->add_option("--fault", o->local.fault, "Simulated lab: inject a fault (see labseq dryrun --help)");
  sub->add_option("--fault-seed", o->local.faultSeed, "Simulated lab: fault seed");
  sub->add_option("--rt-priority", o->local.realtimePriority, "SCHED_FIFO priority of the loop thread (default 0: normal)");
  sub->add_flag("--keep-last-good", o->local.keepLastGood, "Run the last good version when an edit breaks the check");
  sub->callback([o, &exitCode] {
    // The signals are taken by sigwait below; every thread started from here inherits the mask.
    sigset_t set;
    sigemptyset(&set);
    sigaddset(&set, SIGINT);
    sigaddset(&set, SIGTERM);
    pthread_sigmask(SIG_BLOCK, &set, nullptr);
    // A reader of the start-up lines that goes away (a supervisor, a test reading the first line)
    // must not kill the server with SIGPIPE: a failed write to stdout is not worth a stop.
    std::signal(SIGPIPE, SIG_IGN);
    if (o->local.roots.empty()) o->local.roots = defaultRoots();
    if (o->tokenFile.empty()) o->tokenFile = o->local.journal + ".token";
    // Typed lines (the `exec` method, labseq repl --connect) are compiled from a scratch file here.
    if (o->local.scratchDir.empty()) o->local.scratchDir = o->local.journal + ".lines";
    std::string why;
    auto lab = server::openLocalLab(o->local, why);  // first: a missing journal leaves no token file behind
    if (!lab) {
      std::cerr << "labseq serve: " << why << "\n";
      exitCode = 2;
      return;
    }
    bool created = false;
    if (!server::loadOrCreateToken(o->tokenFile, o->net.token, why, &created)) {
      std::cerr << "labseq serve: " << why << "\n";
      exitCode = 2;
      return;
    }
    std::cerr << "labseq serve: inventory from " << lab->inventorySource << "\n";
    if (created) std::cerr << "labseq serve: generated a new access token in " << o->tokenFile << " (mode 0600)\n";
    o->net.roots = o->local.roots;
    o->sila.address = o->net.address;
    o->sila.plain = o->net.plain;
    o->sila.identityFile = o->local.journal + ".sila";
    bool selfSigned = false;
    if (!o->noSila && !tlsMaterial(o->net, o->sila, selfSigned, why)) {
      std::cerr << "labseq serve: " << why << "\n";
      exitCode = 2;
      return;
    }
    server::Server srv(o->net, *lab->engine, lab->engine->builtins());
    if (!srv.start(why)) {
      std::cerr << "labseq serve: " << why << "\n";
      exitCode = 2;
      return;
    }
    std::unique_ptr<sila::SilaServer> silaSrv;
    if (!o->noSila) {
      silaSrv = std::make_unique<sila::SilaServer>(o->sila, *lab->engine);
      if (!silaSrv->start(why)) {
        std::cerr << "labseq serve: SiLA 2: " << why << "\n";
        srv.stop();
        exitCode = 2;
        return;
      }
    }
    lab->engine->start();
    std::cout << "labseq serve: listening on " << o->net.address << ":" << srv.port() << " (" << (o->net.plain ? "plain TCP" : "TLS")
              << "), " << lab->description << ", journal " << o->local.journal << ", token file " << o->tokenFile << std::endl;
    if (silaSrv)  // after the first line, which tests and scripts read for the JSON-RPC port
      std::cout << "labseq serve: SiLA 2 on " << o->sila.address << ":" << silaSrv->port() << " (" << (o->sila.plain ? "plain" : "TLS") << ")" << std::endl;
    std::unique_ptr<sila::Announcement> announcement;
    if (silaSrv) {  // announced once the port is bound; without an Avahi daemon the server runs on, warned
      sila::AnnounceOptions ao;
      ao.serverUuid = silaSrv->serverUuid();
      ao.port = silaSrv->port();
      ao.serverName = silaSrv->serverName();
      ao.address = o->sila.address;  // loopback-only servers are announced on lo only
      ao.description = o->sila.description;
      ao.version = o->sila.version;
      if (selfSigned) ao.caPem = o->sila.certPem;
      ao.onProblem = [](const std::string& p) { std::cerr << "labseq serve: SiLA 2 discovery: " << p << "\n"; };
      std::string warning;
      announcement = sila::announce(ao, warning);
      if (!announcement) std::cerr << "labseq serve: WARNING: SiLA 2 without discovery: " << warning << "\n";
    }
    if (o->local.realtimePriority > 0 && !lab->engine->realtime())
      std::cerr << "labseq serve: the loop thread could not get SCHED_FIFO priority " << o->local.realtimePriority << "; running at normal priority\n";
    int sig = 0;
    sigwait(&set, &sig);
    std::cout << "labseq serve: stopping (signal " << sig << ")" << std::endl;
    announcement.reset();
    if (silaSrv) silaSrv->stop();
    srv.stop();
    lab->engine->stop();
    exitCode = 0;
  });
}

}  // namespace labseq::cli
