#pragma once
// An in-process server over the fake robot and test/runtime/server/scripts, on a free loopback port.
#include <chrono>
#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <thread>
#include <unistd.h>

#include "test/runtime/fake_robot.hpp"
#include "runtime/server/auth.hpp"
#include "runtime/server/client.hpp"
#include "runtime/control/engine.hpp"
#include "runtime/server/server.hpp"

namespace labseq::test {

using server::json;

inline std::string tmpDir(const std::string& name) {
  std::string d = std::string(LABSEQ_SERVER_TEST_TMP) + "/" + name + "-" + std::to_string(::getpid());
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d;
}

// How a Rig's runtime starts: on the journal a Rig of that name left (as a restart does), and
// with the operator's --keep-last-good.
struct RigSetup {
  bool reopen = false;
  bool keepLastGood = false;
};

struct Rig {
  FakeRobot robot;
  std::unique_ptr<control::Engine> engine;
  std::unique_ptr<server::Server> srv;
  std::string dir, token = server::randomToken();
  std::vector<std::string> roots;
  std::string logText;

  explicit Rig(const std::string& name, double tick = 0.002, std::vector<std::string> dbRoots = {"test/runtime/server/scripts"}, bool plain = true,
               std::string cert = {}, std::string key = {}, const std::function<void(server::ServerOptions&)>& tune = {},
               RigSetup setup = {}) {
    dir = setup.reopen ? std::string(LABSEQ_SERVER_TEST_TMP) + "/" + name + "-" + std::to_string(::getpid()) : tmpDir(name);
    roots = dbRoots;
    control::EngineOptions eo;
    eo.runtime.roots = roots;
    eo.runtime.journal = dir + "/journal";
    eo.runtime.createJournal = !setup.reopen;
    eo.runtime.keepLastGood = setup.keepLastGood;
    eo.tick = tick;
    eo.progressInterval = 0.02;
    eo.runtime.scratchDir = dir + "/scratch";
    eo.realtimePriority = 20;
    engine = std::make_unique<control::Engine>(eo, robot, robot);
    std::string why;
    if (!engine->open(why)) throw std::runtime_error("engine: " + why);
    engine->start();
    server::ServerOptions so;
    so.port = 0;
    so.plain = plain;
    so.certFile = cert;
    so.keyFile = key;
    so.token = token;
    so.roots = roots;
    so.maxFrame = 4096;
    so.log = [this](const std::string& s) { logText += s + "\n"; };
    if (tune) tune(so);
    srv = std::make_unique<server::Server>(so, *engine, engine->builtins());
    if (!srv->start(why)) throw std::runtime_error("server: " + why);
  }
  ~Rig() {
    srv->stop();
    engine->stop();
  }
  std::unique_ptr<server::Client> client(bool login = true, bool lock = false) {
    auto c = std::make_unique<server::Client>();
    std::string why;
    if (!c->connect("127.0.0.1", srv->port(), why)) throw std::runtime_error(why);
    if (login && !c->login(token, why, lock)) throw std::runtime_error(why);
    return c;
  }
};

// Calls and returns the whole response (throws on I/O failure).
inline json call(server::Client& c, const std::string& method, json params = json::object(), double timeout = 10) {
  json r;
  std::string why;
  if (!c.call(method, params, r, why, timeout)) throw std::runtime_error(method + ": " + why);
  return r;
}
inline int errorCode(const json& r) { return r.contains("error") ? r["error"].value("code", 0) : 0; }

// Waits for the execution notification with a final status; returns it (null on timeout).
inline json waitEnd(server::Client& c, int64_t id, double timeout = 20, std::vector<json>* progress = nullptr) {
  auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout);
  while (std::chrono::steady_clock::now() < deadline) {
    json m;
    std::string why;
    if (!c.next(m, 0.5, why)) {
      if (why == "timeout") continue;
      return nullptr;
    }
    if (m.value("method", "") == "progress" && progress) progress->push_back(m["params"]);
    if (m.value("method", "") == "execution" && m["params"].value("execution", json(0)) == id) {
      std::string st = m["params"].value("status", "");
      if (st != "running" && st != "paused" && st != "waiting") return m["params"];
    }
  }
  return nullptr;
}

}  // namespace labseq::test
