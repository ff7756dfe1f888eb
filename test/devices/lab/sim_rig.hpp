#pragma once
// The simulated lab served in-process (an Engine and a Server over lab::SimRobot, runtime scripts
// {"scripts", "stdlib"}), and a process-control client that invokes the 25 steps of
// SampleManagement one by one. Used by test_host_policy.cpp and bench_one_by_one.cpp.
#include <fstream>
#include <memory>
#include <regex>
#include <string>
#include <vector>

#include "devices/lab/sim_robot.hpp"
#include "test/runtime/server/fixture.hpp"

namespace labseq::test {

struct SimRig {
  std::unique_ptr<lab::SimRobot> robot;
  std::unique_ptr<control::Engine> engine;
  std::unique_ptr<server::Server> srv;
  std::string dir, token = server::randomToken();

  // tick 0: unpaced; else one poll per tick advances the lab by tick x speed simulated seconds.
  SimRig(const std::string& name, lab::LabOptions lo, double tick = 0, double speed = 1,
         std::vector<std::string> roots = {"scripts", "stdlib"}) {
    dir = tmpDir(name);
    lo.chunk = tick > 0 ? tick * speed : 2.0;
    robot = std::make_unique<lab::SimRobot>(lo);
    control::EngineOptions eo;
    eo.runtime.roots = roots;
    eo.runtime.journal = dir + "/journal";
    eo.runtime.createJournal = true;
    eo.runtime.scratchDir = dir + "/scratch";
    eo.tick = tick;
    eo.progressInterval = 0.05;
    engine = std::make_unique<control::Engine>(eo, robot->robot(), robot->robot());
    std::string why;
    if (!engine->open(why)) throw std::runtime_error("engine: " + why);
    engine->start();
    server::ServerOptions so;
    so.port = 0;
    so.plain = true;
    so.token = token;
    so.roots = roots;
    srv = std::make_unique<server::Server>(so, *engine, engine->builtins());
    if (!srv->start(why)) throw std::runtime_error("server: " + why);
  }
  ~SimRig() {
    srv->stop();
    engine->stop();
  }
  std::unique_ptr<server::Client> client(bool lock = true) {
    auto c = std::make_unique<server::Client>();
    std::string why;
    if (!c->connect("127.0.0.1", srv->port(), why)) throw std::runtime_error(why);
    if (!c->login(token, why, lock)) throw std::runtime_error(why);
    return c;
  }
};

// Runs a method that starts an execution (invoke or exec) and waits for its end: the final
// execution record, or the error response when it was refused.
inline json runToEnd(server::Client& c, const std::string& method, const json& params, double timeout = 600) {
  json r = call(c, method, params);
  if (r.contains("error")) return r;
  json end = waitEnd(c, r["result"]["execution"].get<int64_t>(), timeout);
  if (end.is_null()) throw std::runtime_error(method + ": no end within the timeout");
  return end;
}

// The calls of scripts/SampleManagement.seq, in order.
inline std::vector<std::string> sampleManagementSteps() {
  std::ifstream in("scripts/SampleManagement.seq");
  std::vector<std::string> steps;
  std::string line;
  const std::regex call(R"(^\s*call\s+(\w+)\s*$)");
  std::smatch m;
  while (std::getline(in, line))
    if (std::regex_match(line, m, call)) steps.push_back(m[1]);
  return steps;
}

}  // namespace labseq::test
