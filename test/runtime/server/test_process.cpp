// With the labseq program and the simulated lab: the process-control client over the network, a
// SIGKILL of `labseq serve` in the middle of the sequence and the restart that recovers the state
// and the execution's outcome from the journal, and the REPL under tmux.
#include <doctest/doctest.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fcntl.h>
#include <filesystem>
#include <fstream>
#include <regex>
#include <signal.h>
#include <sys/wait.h>
#include <thread>
#include <unistd.h>

#include "test/runtime/server/fixture.hpp"
#include "test/runtime/server/serve_child.hpp"

using namespace labseq;
using namespace labseq::test;
using server::json;

TEST_CASE("the Python process-control client invokes the full sequence and sees progress and the result") {
  std::string dir = tmpDir("pyclient");
  Child c = spawnServer(dir, {"--tick", "0"});  // unpaced: the simulated lab as fast as it goes
  REQUIRE_MESSAGE(c.port != 0, c.output);
  std::string out = run("python3 " LABSEQ_CLIENT_PY " --port " + std::to_string(c.port) + " --token-file " + dir + "/token 2>&1");
  stopChild(c);
  INFO(out);
  CHECK(out.find("function SampleManagement") != std::string::npos);
  CHECK(out.find("progress 1/25 UnparkCharger") != std::string::npos);
  CHECK(out.find("progress 25/25 ParkCharger") != std::string::npos);
  CHECK(out.find("result: finished") != std::string::npos);
  CHECK(out.find("execution.get: finished") != std::string::npos);
  CHECK(out.find("holding=charger") != std::string::npos);
}

TEST_CASE("SIGKILL of labseq serve mid-function; the restart recovers the state and the outcome from the journal") {
  std::string dir = tmpDir("restart");
  Child c = spawnServer(dir, {"--tick", "0.01", "--speed", "20"});
  REQUIRE_MESSAGE(c.port != 0, c.output);
  int64_t id = 0;
  std::string token = readToken(dir);
  {
    auto cl = server::Client();
    std::string why;
    REQUIRE(cl.connect("127.0.0.1", c.port, why));
    REQUIRE(cl.login(token, why, true));
    json r = call(cl, "invoke", {{"function", "SampleManagement"}});
    REQUIRE_MESSAGE(!r.contains("error"), r.dump());
    id = r["result"]["execution"].get<int64_t>();
    // Wait until an action from the third on has run for 150 ms (it moves once the journal holds
    // its start), then kill the server without warning.
    auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
    int step = 0;
    auto stepSince = std::chrono::steady_clock::now();
    bool underWay = false;
    while (!underWay && std::chrono::steady_clock::now() < deadline) {
      json m;
      if (!cl.next(m, 1, why)) continue;
      if (m.value("method", "") != "progress") continue;
      const int now = m["params"].value("step", 0);
      if (now != step) step = now, stepSince = std::chrono::steady_clock::now();
      underWay = step >= 3 && std::chrono::steady_clock::now() - stepSince >= std::chrono::milliseconds(150);
    }
    REQUIRE(underWay);
  }
  stopChild(c, SIGKILL);
  Child again = spawnServer(dir, {"--tick", "0.01"});
  REQUIRE_MESSAGE(again.port != 0, again.output);
  server::Client cl;
  std::string why;
  REQUIRE(cl.connect("127.0.0.1", again.port, why));
  REQUIRE(cl.login(token, why));
  json x = call(cl, "execution.get", {{"execution", id}});
  INFO(x.dump());
  REQUIRE(x.contains("result"));
  CHECK(x["result"]["status"] == "interrupted");
  CHECK(x["result"]["function"] == "SampleManagement");
  CHECK(x["result"]["error"]["code"] == server::code::kInterrupted);
  CHECK(x["result"]["error"]["data"]["interrupted"].size() >= 1);  // the action that ran
  json st = call(cl, "state")["result"]["attributes"];
  bool anyUnknown = false;
  for (auto& [k, v] : st.items()) anyUnknown = anyUnknown || v == "unknown";
  CHECK(anyUnknown);  // what the interrupted action would have changed is unknown until an operator sets it
  // The journal says so too, and a second restart reports the same outcome.
  json j = call(cl, "journal", {{"limit", 200}})["result"]["records"];
  bool interruptedEnd = false;
  for (auto& rec : j) interruptedEnd = interruptedEnd || rec.value("outcome", "") == "interrupted";
  CHECK(interruptedEnd);
  cl.close();
  stopChild(again);
  Child third = spawnServer(dir, {"--tick", "0.01"});
  REQUIRE(third.port != 0);
  server::Client cl3;
  REQUIRE(cl3.connect("127.0.0.1", third.port, why));
  REQUIRE(cl3.login(token, why));
  CHECK(call(cl3, "execution.get", {{"execution", id}})["result"]["status"] == "interrupted");
  cl3.close();
  stopChild(third);
}


TEST_CASE("the REPL under tmux: checked lines, completion, :state, Ctrl-C stops the motion and not the REPL") {
  // (The simulated lab finishes a `wait` at its first poll, so the long motion is a real action.)
  if (std::system("command -v tmux >/dev/null 2>&1") != 0) {
    MESSAGE("tmux is not installed (see .ci/deps): skipped");
    return;
  }
  std::string dir = tmpDir("repl");  // the local REPL journals its simulated lab apart: no journal to make
  std::string session = "labseq_repl_test_" + std::to_string(::getpid());
  std::string cmd = std::string(LABSEQ_BIN) + " repl --db scripts --db stdlib --history " + dir + "/history --speed 0.5";
  tmux("new-session -d -s " + session + " -x 160 -y 50 -c " + std::filesystem::current_path().string() + " 'HOME=" + dir + " " + cmd + "; sleep 30'");
  REQUIRE_MESSAGE(waitFor(session, "labseq> ", 60), capture(session));

  tmux("send-keys -t " + session + " 'mobile forwrd 0.1m' Enter");
  CHECK_MESSAGE(waitFor(session, "forwrd", 20), capture(session));
  CHECK_MESSAGE(waitFor(session, "error -32005: refused: these lines do not pass the check", 20), capture(session));

  tmux("send-keys -t " + session + " 'wait 0.5s' Enter");
  CHECK_MESSAGE(waitFor(session, "ok (", 30), capture(session));

  tmux("send-keys -t " + session + " 'call UnparkCh' Tab");
  CHECK_MESSAGE(waitFor(session, "call UnparkCharger", 10), capture(session));
  tmux("send-keys -t " + session + " C-u");

  tmux("send-keys -t " + session + " ':state' Enter");
  CHECK_MESSAGE(waitFor(session, "holding=charger", 20), capture(session));

  tmux("send-keys -t " + session + " 'call UnparkCharger' Enter");  // about 3.6 s of platform and arm motion at 0.5x
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));
  tmux("send-keys -t " + session + " C-c");
  CHECK_MESSAGE(waitFor(session, "^C: stopping the motion", 20), capture(session));
  CHECK_MESSAGE(waitFor(session, "aborted", 20), capture(session));
  // The interrupted function's CHANGES became unknown, and the robot's sensors (docked at the
  // charger, or the arm parked away from it) re-established holding.
  CHECK_MESSAGE(waitFor(session, "re-established from the robot's sensors: holding=", 20), capture(session));
  tmux("send-keys -t " + session + " ':state' Enter");
  CHECK_MESSAGE(waitFor(session, "gripper=empty", 20), capture(session));  // the REPL is still there
  tmux("send-keys -t " + session + " ':quit' Enter");
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  tmux("kill-session -t " + session);
}
