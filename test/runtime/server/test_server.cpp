// The server over the fake robot: bad input leaves the server and the robot unchanged; the
// methods, the one-at-a-time policy, the lock, the defined errors, reconnecting, TLS.
#include <doctest/doctest.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "test/runtime/server/fixture.hpp"

using namespace labseq;
using namespace labseq::test;
using server::json;
namespace code = server::code;

namespace {
json attributes(server::Client& c) { return call(c, "state")["result"]["attributes"]; }
}  // namespace

TEST_CASE("bad input gets JSON-RPC errors; the server and the robot are unchanged") {
  Rig rig("badinput");
  auto observer = rig.client();
  json before = attributes(*observer);
  std::string why;

  SUBCASE("before auth, and with a wrong token") {
    auto c = rig.client(false);
    json r = call(*c, "status");
    CHECK(errorCode(r) == code::kUnauthenticated);
    r = call(*c, "auth", {{"token", std::string(64, '0')}});
    CHECK(errorCode(r) == code::kUnauthenticated);
    json more;
    CHECK_FALSE(c->call("ping", {}, more, why, 2));  // closed after the refusal
    CHECK(rig.logText.find("wrong token") != std::string::npos);
  }
  SUBCASE("malformed JSON, a batch, no method, positional params") {
    auto c = rig.client();
    REQUIRE(c->sendRaw(server::frame("{\"jsonrpc\":\"2.0\",\"id\":1,"), why));
    json r;
    REQUIRE(c->readMessage(r, 5, why));
    CHECK(errorCode(r) == code::kParseError);
    REQUIRE(c->sendRaw(server::frame("[1,2]"), why));
    REQUIRE(c->readMessage(r, 5, why));
    CHECK(errorCode(r) == code::kInvalidRequest);
    REQUIRE(c->sendRaw(server::frame(R"({"jsonrpc":"2.0","id":5})"), why));
    REQUIRE(c->readMessage(r, 5, why));
    CHECK(errorCode(r) == code::kInvalidRequest);
    CHECK(r["id"] == 5);
    REQUIRE(c->sendRaw(server::frame(std::string("\xff\xfe\x00garbage", 10)), why));
    REQUIRE(c->readMessage(r, 5, why));
    CHECK(errorCode(r) == code::kParseError);
    CHECK(call(*c, "ping")["result"]["pong"] == true);  // still usable
  }
  SUBCASE("a frame over the size limit closes that connection only") {
    auto c = rig.client();
    REQUIRE(c->sendRaw(server::frame(std::string(5000, ' ')), why));
    json r;
    REQUIRE(c->readMessage(r, 5, why));
    CHECK(errorCode(r) == code::kFrameTooLarge);
    CHECK_FALSE(c->readMessage(r, 2, why));
    CHECK(call(*observer, "ping")["result"]["pong"] == true);
  }
  SUBCASE("unknown methods and wrong parameter types") {
    auto c = rig.client(true, true);
    CHECK(errorCode(call(*c, "frobnicate")) == code::kMethodNotFound);
    CHECK(errorCode(call(*c, "invoke", {{"function", 5}})) == code::kInvalidParams);
    CHECK(errorCode(call(*c, "invoke", {{"function", "Tour"}, {"args", "x"}})) == code::kInvalidParams);
    CHECK(errorCode(call(*c, "invoke", {{"function", "Jog"}, {"args", {"12"}}, {"operator", true}})) == code::kInvalidParams);
  // Jog has no checkstate: the process-control interface may not run it (an operator may).
  CHECK(errorCode(call(*c, "invoke", {{"function", "Jog"}, {"args", {"12mm"}}})) == code::kOperatorOnly);  // 12 is no length
    CHECK(errorCode(call(*c, "invoke", {{"function", "Nope"}})) == code::kNoSuchFunction);
    CHECK(errorCode(call(*c, "execution.get", {{"execution", "x"}})) == code::kInvalidParams);
    CHECK(errorCode(call(*c, "execution.get", {{"execution", 999999}})) == code::kNoSuchExecution);
    CHECK(errorCode(call(*c, "journal", {{"limit", -3}})) == code::kInvalidParams);
    CHECK(errorCode(call(*c, "lock.acquire", {{"timeout", "long"}})) == code::kInvalidParams);
    CHECK(errorCode(call(*c, "state.set", {{"attribute", "holding"}, {"value", "flying"}, {"reason", "test"}})) == code::kInvalidParams);
  }
  SUBCASE("control calls without the lock; another client holds it") {
    auto c = rig.client();
    for (const char* m : {"invoke", "pause", "resume", "abort", "reload", "estop.reset", "exec"}) {
      json r = call(*c, m, {{"function", "Tour"}, {"source", "close"}});
      CHECK_MESSAGE(errorCode(r) == code::kLockRequired, m);
    }
    auto holder = rig.client(true, true);
    json r = call(*c, "lock.acquire");
    CHECK(errorCode(r) == code::kLockRequired);
    CHECK(r["error"]["data"]["held"] == true);
    CHECK(errorCode(call(*c, "invoke", {{"function", "Tour"}})) == code::kLockRequired);
    // Observing is allowed.
    CHECK(call(*c, "status")["result"]["lock"]["yours"] == false);
    CHECK(call(*c, "functions.list")["result"]["functions"].size() >= 5);
  }
  CHECK(attributes(*observer) == before);
  CHECK(call(*observer, "status")["result"]["state"] == "idle");
  CHECK(rig.robot.begun == 0);
}

TEST_CASE("functions.list gives parameters, REQUIRES and CHANGES; describe gives the names") {
  Rig rig("list");
  auto c = rig.client();
  json fs = call(*c, "functions.list")["result"]["functions"];
  json drive, tour, jog;
  for (auto& f : fs) {
    if (f["name"] == "Drive") drive = f;
    if (f["name"] == "Tour") tour = f;
    if (f["name"] == "Jog") jog = f;
  }
  REQUIRE(drive.is_object());
  CHECK(drive["requires"][0]["attribute"] == "holding");
  CHECK(drive["requires"][0]["value"] == "charger");
  CHECK(drive["changes"][0]["values"][0] == "free");
  CHECK(drive["declared"] == true);
  CHECK(tour["declared"] == false);  // computed from its calls
  CHECK(tour["requires"].size() == 2);
  CHECK(jog["params"][0]["name"] == "d");
  CHECK(jog["params"][0]["kind"] == "length");
  json d = call(*c, "describe")["result"];
  CHECK(d["functions"].size() == fs.size());
  CHECK(d["commands"].size() > 10);
}

TEST_CASE("invoke: an execution id at once, progress, the result; one function at a time") {
  Rig rig("invoke");
  rig.robot.ticks = 40;  // 40 polls of 2 ms per motion
  auto c = rig.client(true, true);
  auto other = rig.client();
  json r = call(*c, "invoke", {{"function", "Tour"}});
  REQUIRE_MESSAGE(!r.contains("error"), r.dump());
  int64_t id = r["result"]["execution"].get<int64_t>();
  CHECK(r["result"]["status"] == "running");
  json busy = call(*c, "invoke", {{"function", "Drive"}});
  CHECK(errorCode(busy) == code::kBusy);
  CHECK(busy["error"]["data"]["execution"] == id);
  CHECK(call(*other, "status")["result"]["state"] == "running");
  std::vector<json> progress;
  json end = waitEnd(*c, id, 20, &progress);
  REQUIRE(end.is_object());
  CHECK(end["status"] == "finished");
  REQUIRE(progress.size() >= 3);
  CHECK(progress.back()["steps"] == 4);
  bool sawRemaining = false;
  for (auto& p : progress) sawRemaining = sawRemaining || p["remaining_s"].is_number();
  CHECK(sawRemaining);
  CHECK(attributes(*other)["holding"] == "charger");
  CHECK(rig.robot.begun == 5);
  CHECK(call(*other, "execution.get", {{"execution", id}})["result"]["status"] == "finished");
  // The journal has the invocations of the called functions.
  json j = call(*other, "journal", {{"limit", 100}})["result"]["records"];
  int starts = 0;
  for (auto& rec : j) starts += rec["kind"] == "start";
  CHECK(starts == 4);
}

TEST_CASE("a dropped connection does not abort; the result is there after reconnecting") {
  Rig rig("reconnect");
  rig.robot.ticks = 30;
  int64_t id;
  {
    auto c = rig.client(true, true);
    json r = call(*c, "invoke", {{"function", "Tour"}});
    REQUIRE(!r.contains("error"));
    id = r["result"]["execution"].get<int64_t>();
  }  // dropped
  auto c = rig.client();
  json x;
  for (int i = 0; i < 200; ++i) {
    x = call(*c, "execution.get", {{"execution", id}})["result"];
    if (x["status"] == "finished") break;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  CHECK(x["status"] == "finished");
  CHECK(attributes(*c)["holding"] == "charger");
}

TEST_CASE("refused by the state machine: which attribute, its value and what was required") {
  Rig rig("refused");
  auto c = rig.client(true, true);
  json r = call(*c, "invoke", {{"function", "Back"}});  // requires holding=free, it is charger
  REQUIRE(!r.contains("error"));
  json end = waitEnd(*c, r["result"]["execution"].get<int64_t>());
  REQUIRE(end.is_object());
  CHECK(end["status"] == "failed");
  CHECK(end["error"]["code"] == code::kStateRefused);
  auto f = end["error"]["data"]["failures"][0];
  CHECK(f["attribute"] == "holding");
  CHECK(f["value"] == "charger");
  CHECK(f["required"] == "free");
  CHECK(rig.robot.begun == 0);
}

TEST_CASE("device fault: which device, command and line; the CHANGES become unknown") {
  Rig rig("fault");
  rig.robot.failNext = true;
  auto c = rig.client(true, true);
  json r = call(*c, "invoke", {{"function", "Drive"}});
  REQUIRE(!r.contains("error"));
  json end = waitEnd(*c, r["result"]["execution"].get<int64_t>());
  REQUIRE(end.is_object());
  CHECK(end["error"]["code"] == code::kDeviceFault);
  json d = end["error"]["data"];
  CHECK(d["device"] == "platform");
  CHECK(d["command"] == "mobile forward");
  CHECK(d["function"] == "Drive");
  CHECK(d["line"] == 7);
  CHECK(d["source"] == "mobile forward 0.1m");
  CHECK(end["error"]["message"].get<std::string>().find("CAN odometry timeout") != std::string::npos);
  CHECK(attributes(*c)["holding"] == "unknown");
  CHECK(rig.robot.halts >= 1);
}

TEST_CASE("pause, resume, abort; the emergency stop latches until reset, from any client") {
  Rig rig("control");
  rig.robot.ticks = 100;
  auto c = rig.client(true, true);
  auto observer = rig.client();
  json r = call(*c, "invoke", {{"function", "Tour"}});
  int64_t id = r["result"]["execution"].get<int64_t>();
  CHECK(call(*c, "pause")["result"]["status"] == "paused");
  int polls = rig.robot.polls;
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  CHECK(rig.robot.polls == polls);  // paused: not stepped
  CHECK(call(*observer, "status")["result"]["state"] == "paused");
  CHECK(call(*c, "resume")["result"]["status"] == "running");
  CHECK(call(*c, "abort", {{"reason", "operator test"}})["result"]["status"] == "aborted");
  json end = waitEnd(*c, id);
  REQUIRE(end.is_object());
  CHECK(end["status"] == "aborted");
  CHECK(end["error"]["code"] == code::kAborted);

  CHECK(attributes(*c)["holding"] == "unknown");  // Drive was interrupted: an operator must say
  CHECK(!call(*c, "state.set", {{"attribute", "holding"}, {"value", "charger"}, {"reason", "seen at the charger"}}).contains("error"));
  r = call(*c, "invoke", {{"function", "Drive"}});
  REQUIRE(!r.contains("error"));
  id = r["result"]["execution"].get<int64_t>();
  // Under way first (the drive starts once the journal holds its checkstate): stopped before it
  // moved, Drive would change nothing.
  const int polled = rig.robot.polls;
  for (int i = 0; i < 2000 && rig.robot.polls == polled; ++i) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  REQUIRE(rig.robot.polls > polled);
  json es = call(*observer, "estop", {{"reason", "test"}});  // no lock needed
  CHECK(es["result"]["estop"] == true);
  end = waitEnd(*c, id);
  REQUIRE(end.is_object());
  CHECK(end["status"] == "aborted");
  CHECK(call(*observer, "status")["result"]["state"] == "estopped");
  CHECK(errorCode(call(*c, "invoke", {{"function", "Drive"}})) == code::kEmergencyStop);
  CHECK(errorCode(call(*observer, "estop.reset")) == code::kLockRequired);
  CHECK(call(*c, "estop.reset")["result"]["estop"] == false);
  CHECK(call(*c, "status")["result"]["state"] == "idle");
  CHECK(attributes(*c)["holding"] == "unknown");  // Drive was aborted after its checkstate
}

TEST_CASE("a journal lost while a function runs: the invocation stops as a journal failure, the robot halted, the state as a restart finds it") {
  Rig rig("journal-lost");
  rig.robot.ticks = 20;
  auto c = rig.client(true, true);
  json r = call(*c, "invoke", {{"function", "Tour"}});
  REQUIRE_MESSAGE(!r.contains("error"), r.dump());
  const int64_t id = r["result"]["execution"].get<int64_t>();
  const int polled = rig.robot.polls;
  for (int i = 0; i < 2000 && rig.robot.polls == polled; ++i) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  REQUIRE(rig.robot.polls > polled);  // Drive is under way
  const int halts = rig.robot.halts;
  std::filesystem::remove(rig.dir + "/journal");  // its next commit finds the file gone
  json end = waitEnd(*c, id);
  REQUIRE(end.is_object());
  INFO(end.dump());
  CHECK(end["status"] == "failed");
  CHECK(end["error"]["code"] == code::kExecutionFailed);
  CHECK(end["error"]["message"].get<std::string>().find("the journal cannot be written") != std::string::npos);
  CHECK(rig.robot.halts > halts);
  // The journal holds Drive (or Tour's next function) started and never ended: unknown, not "free".
  CHECK(attributes(*c)["holding"] == "unknown");
  CHECK(errorCode(call(*c, "invoke", {{"function", "Tour"}})) != 0);  // nothing runs on a journal that stopped
}

TEST_CASE("the control lock lapses after its timeout without calls; the holder renews it by calling") {
  Rig rig("lock");
  auto a = rig.client(true);
  auto b = rig.client(true);
  json r = call(*a, "lock.acquire", {{"timeout", 0.4}});
  REQUIRE(!r.contains("error"));
  std::string lockId = r["result"]["lock_id"];
  for (int i = 0; i < 4; ++i) {  // 0.8 s of calls every 0.2 s keep it
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
    CHECK(call(*a, "ping")["result"]["pong"] == true);
  }
  CHECK(errorCode(call(*b, "lock.acquire")) == code::kLockRequired);
  std::this_thread::sleep_for(std::chrono::milliseconds(700));
  CHECK(call(*b, "status")["result"]["lock"]["held"] == false);
  r = call(*b, "lock.acquire");
  CHECK(!r.contains("error"));
  CHECK(errorCode(call(*a, "reload")) == code::kLockRequired);
}

TEST_CASE("lint: diagnostics JSON for a script text, against the database") {
  Rig rig("lint");
  auto c = rig.client();
  json r = call(*c, "lint", {{"source", "function Extra\n  checkstate REQUIRES holding=chargr CHANGES holding=free\n  mobile forward 0.1m\nend\n"}})["result"];
  CHECK(r["ok"] == false);
  REQUIRE(r["diagnostics"].size() >= 1);
  CHECK(r["diagnostics"][0]["file"] == "<input>");
  CHECK(r["diagnostics"][0]["line"] == 2);
  CHECK(r["diagnostics"][0]["message"].get<std::string>().find("chargr") != std::string::npos);
  r = call(*c, "lint", {{"source", "function Extra\n  call Drive\nend\n"}})["result"];
  CHECK(r["ok"] == true);
  // Replacing a file of the database: no 'defined twice'.
  r = call(*c, "lint", {{"source", "attribute holding in {charger, free} = charger\nattribute gripper in {empty, tube} = empty\nfunction Tour\n  mobile forward 1cm\nend\n"},
                        {"path", "test/runtime/server/scripts/test.seq"}})["result"];
  CHECK(r["ok"] == true);
}

TEST_CASE("refused by the checker: an edit that breaks the check refuses the invoke with the diagnostics") {
  std::string db = tmpDir("checkdb");
  std::filesystem::copy_file("test/runtime/server/scripts/test.seq", db + "/test.seq");
  Rig rig("checker", 0.002, {db});
  auto c = rig.client(true, true);
  std::ofstream(db + "/broken.seq") << "function Broken\n  mobile forwad 1m\nend\n";
  json r = call(*c, "invoke", {{"function", "Drive"}});
  CHECK(errorCode(r) == code::kCheckRefused);
  REQUIRE(r["error"]["data"]["diagnostics"].size() >= 1);
  // The state machine is checked beside the error, so a warning of another file may come first.
  const json& diags = r["error"]["data"]["diagnostics"];
  CHECK(std::any_of(diags.begin(), diags.end(), [](const json& d) {
    return d["severity"] == "error" && d["file"].get<std::string>().find("broken.seq") != std::string::npos;
  }));
  std::filesystem::remove(db + "/broken.seq");
  r = call(*c, "reload");
  CHECK(r["result"]["ok"] == true);
  r = call(*c, "invoke", {{"function", "Drive"}});
  CHECK(!r.contains("error"));
}

TEST_CASE("exec: a typed line is checked like a script before it runs") {
  Rig rig("exec");
  auto c = rig.client(true, true);
  json r = call(*c, "exec", {{"source", "mobile forwrd 0.1m"}});
  CHECK(errorCode(r) == code::kCheckRefused);
  CHECK(r["error"]["message"] == "refused: these lines do not pass the check");  // not the scripts
  CHECK(rig.robot.begun == 0);
  r = call(*c, "exec", {{"source", "mobile forward 120"}});  // no unit
  CHECK(errorCode(r) == code::kCheckRefused);
  r = call(*c, "exec", {{"source", "mobile forward 0.1m"}});
  REQUIRE_MESSAGE(!r.contains("error"), r.dump());
  json end = waitEnd(*c, r["result"]["execution"].get<int64_t>());
  REQUIRE(end.is_object());
  CHECK(end["status"] == "finished");
  CHECK(rig.robot.begun == 1);
  // The database is whole again afterwards.
  r = call(*c, "invoke", {{"function", "Grab"}});
  CHECK(!r.contains("error"));
}

TEST_CASE("with --keep-last-good, lines that fail the check are refused: the lines typed before are not run again") {
  Rig rig("keeplines", 0.002, {"test/runtime/server/scripts"}, true, {}, {}, {}, {.keepLastGood = true});
  auto c = rig.client(true, true);
  json r = call(*c, "exec", {{"source", "mobile forward 0.1m"}});
  REQUIRE_MESSAGE(!r.contains("error"), r.dump());
  REQUIRE(waitEnd(*c, r["result"]["execution"].get<int64_t>())["status"] == "finished");
  CHECK(rig.robot.begun == 1);
  r = call(*c, "exec", {{"source", "mobile forwrd 0.1m"}});
  CHECK(errorCode(r) == code::kCheckRefused);
  CHECK(r["error"]["message"] == "refused: these lines do not pass the check");
  CHECK(rig.robot.begun == 1);
}

TEST_CASE("TLS with the operator's certificate; a plain client cannot talk to it") {
  std::string dir = tmpDir("tls");
  std::string cmd = "openssl req -x509 -newkey rsa:2048 -nodes -keyout " + dir + "/key.pem -out " + dir +
                    "/cert.pem -days 2 -subj /CN=localhost -addext subjectAltName=IP:127.0.0.1,DNS:localhost >/dev/null 2>&1";
  REQUIRE(std::system(cmd.c_str()) == 0);
  Rig rig("tlsrig", 0.002, {"test/runtime/server/scripts"}, false, dir + "/cert.pem", dir + "/key.pem");
  server::Client c;
  std::string why;
  server::ClientTls tls;
  tls.enabled = true;
  tls.caFile = dir + "/cert.pem";
  REQUIRE_MESSAGE(c.connect("127.0.0.1", rig.srv->port(), why, tls), why);
  REQUIRE_MESSAGE(c.login(rig.token, why), why);
  CHECK(call(c, "status")["result"]["state"] == "idle");
  server::Client plain;
  REQUIRE(plain.connect("127.0.0.1", rig.srv->port(), why));
  json r;
  CHECK_FALSE(plain.call("auth", {{"token", rig.token}}, r, why, 2));
  // Without --plain and without a certificate the server does not start.
  control::EngineOptions eo;
  server::ServerOptions so;
  so.token = rig.token;
  so.port = 0;
  server::Server s(so, *rig.engine, rig.engine->builtins());
  CHECK_FALSE(s.start(why));
  CHECK(why.find("--plain") != std::string::npos);
}

TEST_CASE("execution.get follows a running execution; an ended record's progress carries its final status") {
  Rig rig("execget");
  rig.robot.ticks = 50;
  auto c = rig.client(true, true);
  json r = call(*c, "invoke", {{"function", "Tour"}});
  REQUIRE(!r.contains("error"));
  const int64_t id = r["result"]["execution"].get<int64_t>();
  json x;
  for (int i = 0; i < 100; ++i) {  // until a progress past the first step has reached the network side
    x = call(*c, "execution.get", {{"execution", id}})["result"];
    if (x.value("step", 0) >= 2) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  CHECK(x["status"] == "running");
  CHECK(x["step"].get<int>() >= 2);
  CHECK(x["elapsed_s"].get<double>() > 0);
  CHECK(call(*c, "abort", {{"reason", "test"}})["result"]["status"] == "aborted");
  json end = waitEnd(*c, id);
  REQUIRE(end.is_object());
  CHECK(end["progress"]["status"] == "aborted");
  CHECK(call(*c, "execution.get", {{"execution", id}})["result"]["progress"]["status"] == "aborted");
}
