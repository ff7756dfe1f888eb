#pragma once
// What bench_server and bench_server_rt share: the simulated lab served by `labseq serve`'s engine
// and server in-process, paced at `tick` with `speed` x real time (one robot poll per tick
// advances the lab by tick * speed simulated seconds), on a fresh journal that may start with
// `history` earlier sample records (a lab's journal is never fresh). Throws with the reason when
// the engine or the server cannot start. $LABSEQ_BENCH_JOURNAL_DIR puts the journal elsewhere
// (e.g. /dev/shm: the same commits without the disk's fsync, to tell the loop's own work apart).
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <memory>
#include <stdexcept>
#include <string>

#include "devices/lab/sim_robot.hpp"
#include "test/runtime/server/load.hpp"

namespace labseq::test {

struct ServedLab {
  std::unique_ptr<lab::SimRobot> robot;
  std::unique_ptr<control::Engine> engine;
  std::unique_ptr<server::Server> srv;
  std::string token = server::randomToken();

  ServedLab(const std::string& name, double tick, double speed, int history = 0) {
    lab::LabOptions lo;
    lo.chunk = tick * speed;  // simulated seconds per robot poll
    robot = std::make_unique<lab::SimRobot>(lo);
    std::string dir = tmpDir(name);
    if (const char* elsewhere = std::getenv("LABSEQ_BENCH_JOURNAL_DIR")) {
      dir = std::string(elsewhere) + "/" + name + "-" + std::to_string(::getpid());
      std::filesystem::remove_all(dir);
      std::filesystem::create_directories(dir);
    }
    control::EngineOptions eo;
    eo.runtime.roots = {"scripts", "stdlib"};
    eo.runtime.journal = dir + "/journal";
    eo.runtime.createJournal = true;  // dir is fresh
    if (history > 0) {
      std::string why;
      auto rt = Runtime::open(eo.runtime, robot->robot(), robot->robot(), why);
      if (!rt) throw std::runtime_error(why);
      for (int i = 0; i < history; ++i)
        if (auto r = rt->stateMachine().recordSample("bench.history", "{\"i\":" + std::to_string(i) + "}"); !r)
          throw std::runtime_error(r.error().message);
      eo.runtime.createJournal = false;  // the engine opens the one just written
    }
    eo.tick = tick;
    eo.realtimePriority = 20;  // SCHED_FIFO if permitted (realtime() says)
    engine = std::make_unique<control::Engine>(eo, robot->robot(), robot->robot());
    std::string why;
    if (!engine->open(why)) throw std::runtime_error(why);
    engine->start();
    server::ServerOptions so;
    so.port = 0;
    so.plain = true;
    so.token = token;
    so.roots = eo.runtime.roots;
    so.log = [](const std::string&) {};
    srv = std::make_unique<server::Server>(so, *engine, engine->builtins());
    if (!srv->start(why)) throw std::runtime_error(why);
  }
  ~ServedLab() {
    srv->stop();
    engine->stop();
  }
};

}  // namespace labseq::test
