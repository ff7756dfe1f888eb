// The one host through its real front ends (issue 13, findings 8-13): `labseq serve` as a child
// process spoken to over the protocol, and `labseq repl` (local and --connect) under tmux. Step
// mode, the REPL's lock and :set, obstacle notices, typed errors, journaled messages and estops.
#include <doctest/doctest.h>

#include <chrono>
#include <filesystem>
#include <string>
#include <thread>

#include "test/runtime/server/fixture.hpp"
#include "test/runtime/server/serve_child.hpp"

using namespace labseq;
using namespace labseq::test;
using server::json;

namespace {

std::unique_ptr<server::Client> connectTo(const Child& c, const std::string& dir, bool lock) {
  auto cl = std::make_unique<server::Client>();
  std::string why;
  REQUIRE_MESSAGE(cl->connect("127.0.0.1", c.port, why), why);
  REQUIRE_MESSAGE(cl->login(readToken(dir), why, lock), why);
  return cl;
}

// The journal records with this sample key (host.message, host.notice, host.estop).
std::vector<json> samples(server::Client& cl, const std::string& key) {
  std::vector<json> out;
  const json r = call(cl, "journal", {{"limit", 10000}});
  REQUIRE_MESSAGE(r.contains("result"), r.dump());
  for (const auto& rec : r["result"]["records"])
    if (rec.value("key", "") == key) out.push_back(rec);
  return out;
}

// Polls status until the execution pauses with a pause count above `after`, or ends.
json nextPause(server::Client& cl, uint64_t after) {
  auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(30);
  while (std::chrono::steady_clock::now() < deadline) {
    json s = call(cl, "status")["result"];
    if (s["execution"].is_null() && s.value("state", "") == "idle") return s;
    if (s.value("state", "") == "paused" && s["progress"].value("pause", uint64_t{0}) > after) return s;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return nullptr;
}

// Stops the server when the test case ends, a failed REQUIRE included.
struct Stopped {
  Child& c;
  ~Stopped() { stopChild(c); }
};

bool haveTmux() { return std::system("command -v tmux >/dev/null 2>&1") == 0; }

int count(const std::string& text, const std::string& what) {
  int n = 0;
  for (auto at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

}  // namespace

TEST_CASE("finding 8: step mode over the server pauses after every statement and resume runs exactly one") {
  std::string dir = tmpDir("fronts-step");
  Child c = spawnServer(dir, {"--tick", "0.01", "--speed", "20"});
  REQUIRE_MESSAGE(c.port != 0, c.output);
  Stopped guard{c};
  auto cl = connectTo(c, dir, true);
  REQUIRE(call(*cl, "step", {{"on", true}})["result"].is_object());
  json r = call(*cl, "invoke", {{"function", "UnparkCharger"}});
  REQUIRE_MESSAGE(!r.contains("error"), r.dump());
  const int64_t id = r["result"]["execution"].get<int64_t>();
  uint64_t pause = 0;
  int pauses = 0;
  std::vector<int> lines;
  for (;;) {
    json s = nextPause(*cl, pause);
    REQUIRE_MESSAGE(!s.is_null(), "neither paused nor ended within 30 s");
    if (s.value("state", "") != "paused") break;
    INFO(s.dump());
    const uint64_t now = s["progress"]["pause"].get<uint64_t>();
    CHECK(now == pause + 1);  // one resume, one statement, one pause: none skipped
    CHECK(s["progress"]["status"] == "paused");
    pause = now;
    ++pauses;
    lines.push_back(s["progress"].value("line", 0));
    // Paused means paused: the count and the line stay while nobody resumes.
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
    json still = call(*cl, "status")["result"];
    CHECK(still.value("state", "") == "paused");
    CHECK(still["progress"]["pause"] == pause);
    REQUIRE(!call(*cl, "resume").contains("error"));
    REQUIRE(pauses < 50);
  }
  CHECK(pauses >= 2);  // UnparkCharger: checkstate, mobile, message
  for (std::size_t i = 1; i < lines.size(); ++i) CHECK(lines[i] != lines[i - 1]);
  json x = call(*cl, "execution.get", {{"execution", id}})["result"];
  CHECK(x["status"] == "finished");
  cl->close();
}

TEST_CASE("finding 8: the REPL's :step on prompts 'paused at' repeatedly, Enter advances, c continues to the end") {
  if (!haveTmux()) {
    MESSAGE("tmux is not installed (see .ci/deps): skipped");
    return;
  }
  std::string dir = tmpDir("fronts-replstep");
  std::string session = "labseq_fronts_step_" + std::to_string(::getpid());
  std::string cmd = std::string(LABSEQ_BIN) + " repl --db scripts --db stdlib --history " + dir + "/history --speed 20";
  tmux("new-session -d -s " + session + " -x 200 -y 50 -c " + std::filesystem::current_path().string() + " 'HOME=" + dir + " " + cmd + "; sleep 30'");
  REQUIRE_MESSAGE(waitFor(session, "labseq> ", 60), capture(session));
  tmux("send-keys -t " + session + " 'call UnparkCharger' Enter");
  REQUIRE_MESSAGE(waitFor(session, "ok (", 60), capture(session));
  tmux("send-keys -t " + session + " ':step on' Enter");
  REQUIRE_MESSAGE(waitFor(session, "step mode on", 10), capture(session));
  tmux("send-keys -t " + session + " ':invoke PickTubeStorage' Enter");
  REQUIRE_MESSAGE(waitFor(session, "paused at ", 30), capture(session));
  for (int want = 2; want <= 5; ++want) {
    tmux("send-keys -t " + session + " Enter");
    auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(30);
    while (count(capture(session), "paused at ") < want && std::chrono::steady_clock::now() < deadline)
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    INFO(capture(session));
    REQUIRE(count(capture(session), "paused at ") == want);  // exactly one more statement, then the next prompt
  }
  CHECK(count(capture(session), "ok (") == 1);  // still stepping: PickTubeStorage has not ended
  tmux("send-keys -t " + session + " c Enter");
  CHECK_MESSAGE(waitFor(session, "ok (", 120, capture(session).rfind("paused at ")), capture(session));
  const int prompts = count(capture(session), "paused at ");
  CHECK(prompts == 5);  // `c` turned step mode off
  tmux("send-keys -t " + session + " ':state' Enter");
  CHECK_MESSAGE(waitFor(session, "gripper=nunc", 20), capture(session));
  CHECK_MESSAGE(waitFor(session, "step mode off", 20), capture(session));
  tmux("send-keys -t " + session + " ':quit' Enter");
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  tmux("kill-session -t " + session);
}

TEST_CASE("finding 9: repl --connect releases the lock at :quit, :set journals who and why; the local REPL leaves ./labseq.journal alone") {
  if (!haveTmux()) {
    MESSAGE("tmux is not installed (see .ci/deps): skipped");
    return;
  }
  std::string dir = tmpDir("fronts-repllock");
  Child c = spawnServer(dir, {"--tick", "0.01", "--speed", "20"});
  REQUIRE_MESSAGE(c.port != 0, c.output);
  Stopped guard{c};
  std::string session = "labseq_fronts_lock_" + std::to_string(::getpid());
  std::string cmd = std::string(LABSEQ_BIN) + " repl --connect 127.0.0.1:" + std::to_string(c.port) + " --token-file " + dir + "/token --history " +
                    dir + "/history";
  tmux("new-session -d -s " + session + " -x 200 -y 50 -c " + std::filesystem::current_path().string() + " 'HOME=" + dir + " " + cmd + "; sleep 30'");
  REQUIRE_MESSAGE(waitFor(session, "labseq> ", 60), capture(session));
  tmux("send-keys -t " + session + " ':set holding=false \"moved off the charger by hand\"' Enter");
  CHECK_MESSAGE(waitFor(session, "holding=false (journaled)", 20), capture(session));
  auto observer = connectTo(c, dir, false);
  CHECK(call(*observer, "state")["result"]["attributes"]["holding"] == "false");
  // While the REPL runs, its lock keeps other clients out.
  CHECK(errorCode(call(*observer, "lock.acquire", {{"timeout", 5}})) == server::code::kLockRequired);
  tmux("send-keys -t " + session + " ':quit' Enter");
  auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(5);
  json got;
  while (std::chrono::steady_clock::now() < deadline) {  // the REPL's process ends within this
    got = call(*observer, "lock.acquire", {{"timeout", 5}});
    if (!got.contains("error")) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  INFO(got.dump());
  CHECK(!got.contains("error"));  // released at :quit, not held for its timeout
  bool overridden = false;
  const json records = call(*observer, "journal", {{"limit", 200}})["result"]["records"];
  for (const auto& rec : records)
    if (rec.value("kind", "") == "override" && rec.value("attribute", "") == "holding") {
      overridden = true;
      CHECK(rec.value("message", "") == "\"moved off the charger by hand\"");
      CHECK(rec.value("who", "").starts_with("127.0.0.1:"));
    }
  CHECK(overridden);
  observer->close();
  tmux("kill-session -t " + session);
  stopChild(c);

  // The local REPL simulates its lab; its runs are journaled apart, never in the lab's journal
  // ($LABSEQ_JOURNAL, else ./labseq.journal). It runs in the repository (the lab map's folder).
  namespace fs = std::filesystem;
  const std::string env = tmpDir("fronts-replenv") + "/lab.journal";
  const bool hadCwdJournal = fs::exists("labseq.journal");
  const auto cwdStamp = hadCwdJournal ? fs::last_write_time("labseq.journal") : fs::file_time_type{};
  std::string local = std::string(LABSEQ_BIN) + " repl --db scripts --db stdlib --history " + dir + "/history --speed 20";
  tmux("new-session -d -s " + session + "-local -x 200 -y 50 -c " + fs::current_path().string() + " 'HOME=" + dir + " LABSEQ_JOURNAL=" + env + " " +
       local + "; sleep 30'");
  REQUIRE_MESSAGE(waitFor(session + "-local", "labseq> ", 60), capture(session + "-local"));
  CHECK_MESSAGE(waitFor(session + "-local", "its own journal for this session", 5), capture(session + "-local"));
  tmux("send-keys -t " + session + "-local 'call UnparkCharger' Enter");
  CHECK_MESSAGE(waitFor(session + "-local", "ok (", 60), capture(session + "-local"));
  tmux("send-keys -t " + session + "-local ':set gripper=empty checked' Enter");
  CHECK_MESSAGE(waitFor(session + "-local", "gripper=empty (journaled)", 20), capture(session + "-local"));
  tmux("send-keys -t " + session + "-local ':quit' Enter");
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  tmux("kill-session -t " + session + "-local");
  CHECK(!fs::exists(env));
  CHECK(fs::exists("labseq.journal") == hadCwdJournal);
  if (hadCwdJournal) CHECK(fs::last_write_time("labseq.journal") == cwdStamp);
}

TEST_CASE("finding 10: an obstacle reaches subscribed clients as notice notifications and the journal as host.notice") {
  std::string dir = tmpDir("fronts-obstacle");
  Child c = spawnServer(dir, {"--tick", "0", "--fault", "obstacle", "--fault-seed", "1"});
  REQUIRE_MESSAGE(c.port != 0, c.output);
  Stopped guard{c};
  auto watcher = connectTo(c, dir, false);
  REQUIRE(call(*watcher, "subscribe")["result"]["subscribed"] == true);
  auto cl = connectTo(c, dir, true);
  json r = call(*cl, "invoke", {{"function", "SampleManagement"}});
  REQUIRE_MESSAGE(!r.contains("error"), r.dump());
  const int64_t id = r["result"]["execution"].get<int64_t>();
  std::vector<json> notices;
  auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(300);
  bool ended = false;
  while (!ended && std::chrono::steady_clock::now() < deadline) {
    json m;
    std::string why;
    if (!watcher->next(m, 0.5, why)) {
      REQUIRE(why == "timeout");
      continue;
    }
    if (m.value("method", "") == "notice") notices.push_back(m["params"]);
    if (m.value("method", "") == "execution" && m["params"].value("execution", json(0)) == id) {
      const std::string st = m["params"].value("status", "");
      ended = st != "running" && st != "paused" && st != "waiting";
    }
  }
  REQUIRE(ended);
  std::string all;
  for (const auto& n : notices) all += n.dump() + "\n";
  INFO(all);
  int stopped = 0, drove = 0;
  for (const auto& n : notices) {
    if (n.value("source", "") == "script") continue;
    const std::string text = n.value("text", "");
    stopped += text.starts_with("the platform stopped for an obstacle at ") && text.ends_with("; it waits up to 300 s for the path to clear");
    drove += text.starts_with("the obstacle at ") && text.ends_with(" is gone: the platform drives on");
  }
  CHECK(stopped >= 1);
  CHECK(drove >= 1);
  const auto journaled = samples(*watcher, "host.notice");
  REQUIRE(journaled.size() >= 2);
  CHECK(journaled.front()["value"].value("text", "").starts_with("the platform stopped for an obstacle at "));
  CHECK(journaled.front()["value"]["execution"] == id);
  cl->close();
  watcher->close();
}

TEST_CASE("finding 11: typed errors: no such function, state refused, operator only, a journal that cannot be written") {
  std::string dir = tmpDir("fronts-errors");
  Child c = spawnServer(dir, {"--tick", "0"});
  REQUIRE_MESSAGE(c.port != 0, c.output);
  Stopped guard{c};
  auto cl = connectTo(c, dir, true);

  json r = call(*cl, "invoke", {{"function", "UnparkChargr"}});
  INFO(r.dump());
  CHECK(errorCode(r) == server::code::kNoSuchFunction);
  CHECK(r["error"].value("message", "").find("did you mean 'UnparkCharger'?") != std::string::npos);

  r = call(*cl, "invoke", {{"function", "ParkCharger"}});  // REQUIRES holding=false; holding is charger
  json refusal = r;
  if (!r.contains("error")) refusal = json{{"error", waitEnd(*cl, r["result"]["execution"].get<int64_t>())["error"]}};
  INFO(refusal.dump());
  CHECK(errorCode(refusal) == server::code::kStateRefused);
  REQUIRE(refusal["error"]["data"]["failures"].is_array());
  REQUIRE(refusal["error"]["data"]["failures"].size() == 1);
  CHECK(refusal["error"]["data"]["failures"][0]["attribute"] == "holding");
  CHECK(refusal["error"]["data"]["failures"][0]["value"] == "charger");
  CHECK(refusal["error"]["data"]["failures"][0]["required"] == "false");
  CHECK(refusal["error"]["message"] == "ParkCharger refused: requires holding=false, but holding is charger");

  r = call(*cl, "invoke", {{"function", "GoTo"}, {"args", {"storage", "d"}}});  // no checkstate
  INFO(r.dump());
  CHECK(errorCode(r) == server::code::kOperatorOnly);

  // The journal disappears under the server: the next write is an I/O error, not bad params.
  std::filesystem::remove(dir + "/lab.journal");
  r = call(*cl, "state.set", {{"attribute", "holding"}, {"value", "false"}, {"reason", "test"}});
  INFO(r.dump());
  CHECK(errorCode(r) == server::code::kInternal);
  CHECK(r["error"].value("message", "").find("journal") != std::string::npos);
  CHECK(call(*cl, "state")["result"]["attributes"]["holding"] == "charger");  // not set when it could not be journaled
  cl->close();
}

TEST_CASE("sample tracking over the server: the journal keeps the robot's inventory current, as in the dry run") {
  std::string dir = tmpDir("fronts-inventory");
  Child c = spawnServer(dir, {"--tick", "0"});
  REQUIRE_MESSAGE(c.port != 0, c.output);
  Stopped guard{c};
  auto cl = connectTo(c, dir, true);
  const std::vector<json> atStart = samples(*cl, "inventory");
  REQUIRE(atStart.size() == 1);  // where the server starts from
  CHECK(atStart[0]["value"].contains("inventory"));
  CHECK(atStart[0]["value"]["gripper"].is_null());
  json r = call(*cl, "invoke", {{"function", "SampleManagement"}});
  REQUIRE_MESSAGE(!r.contains("error"), r.dump());
  json end = waitEnd(*cl, r["result"]["execution"].get<int64_t>(), 120);
  REQUIRE(end.is_object());
  CHECK(end["status"] == "finished");
  const std::vector<json> after = samples(*cl, "inventory");
  CHECK(after.size() > 4);  // every grip and release of a tube
  bool held = false;
  for (const json& rec : after) held = held || !rec["value"]["gripper"].is_null();
  CHECK(held);  // a record while the gripper held a tube
  CHECK(after.back()["value"]["inventory"] != atStart[0]["value"]["inventory"]);  // tubes moved
  cl->close();
}

TEST_CASE("finding 13: message texts and the emergency stop (who, why) are journaled") {
  std::string dir = tmpDir("fronts-journaled");
  Child c = spawnServer(dir, {"--tick", "0"});
  REQUIRE_MESSAGE(c.port != 0, c.output);
  Stopped guard{c};
  auto cl = connectTo(c, dir, true);
  json r = call(*cl, "invoke", {{"function", "UnparkCharger"}});
  REQUIRE_MESSAGE(!r.contains("error"), r.dump());
  const int64_t id = r["result"]["execution"].get<int64_t>();
  json end = waitEnd(*cl, id, 60);
  REQUIRE(!end.is_null());
  CHECK(end["status"] == "finished");
  std::vector<json> messages;
  auto until = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while (messages.empty() && std::chrono::steady_clock::now() < until) {  // journaled at the loop's next tick
    messages = samples(*cl, "host.message");
    if (messages.empty()) std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  REQUIRE(messages.size() == 1);
  CHECK(messages[0]["value"]["text"] == "undocked from the charger");
  CHECK(messages[0]["value"]["execution"] == id);
  // The message is UnparkCharger's last statement: the VM has returned before the host journals
  // it, and the record still names the function and line that said it.
  CHECK(messages[0]["value"].value("function", "") == "UnparkCharger");
  CHECK(messages[0]["value"].value("line", 0) == 5);

  auto other = connectTo(c, dir, false);  // any authenticated client may stop the robot
  r = call(*other, "estop", {{"reason", "a person in the cell"}});
  INFO(r.dump());
  CHECK(!r.contains("error"));
  auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  std::vector<json> estops;
  while (estops.empty() && std::chrono::steady_clock::now() < deadline) {
    estops = samples(*cl, "host.estop");
    if (estops.empty()) std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  estops = samples(*cl, "host.estop");
  REQUIRE(estops.size() == 1);  // one stop, one record: the fast path's halt is not a second one
  CHECK(estops[0]["value"]["reason"] == "emergency stop: a person in the cell");
  CHECK(estops[0]["value"].value("who", "").starts_with("127.0.0.1:"));
  CHECK(estops[0]["value"]["execution"].is_null());  // nothing was running
  other->close();
  cl->close();
}
