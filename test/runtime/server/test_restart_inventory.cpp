// A restarted `labseq serve` starts from the last `inventory` record of its journal (docs/robot.md,
// "The inventory"): the simulated lab's tubes stand where the robot last journaled them, and the
// robot's own inventory starts from the same record. `--inventory FILE` wins over the journal; a
// last record that is not an inventory stops the start with the journal, the seq and why.
#include <doctest/doctest.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <sys/wait.h>
#include <thread>

#include "runtime/state/state_machine.hpp"
#include "test/devices/lab/script_schema.hpp"
#include "test/runtime/server/fixture.hpp"
#include "test/runtime/server/serve_child.hpp"

using namespace labseq;
using namespace labseq::test;
using server::json;

namespace {

std::unique_ptr<server::Client> connectTo(const Child& c, const std::string& dir) {
  auto cl = std::make_unique<server::Client>();
  std::string why;
  REQUIRE_MESSAGE(cl->connect("127.0.0.1", c.port, why), why);
  REQUIRE_MESSAGE(cl->login(readToken(dir), why, true), why);
  return cl;
}

struct Stopped {  // stops the server when the test case ends, a failed REQUIRE included
  Child& c;
  ~Stopped() { stopChild(c); }
};

// The journal's inventory records, oldest first.
std::vector<json> inventoryRecords(server::Client& cl) {
  std::vector<json> out;
  const json r = call(cl, "journal", {{"limit", 10000}, {"kind", "sample"}});
  REQUIRE_MESSAGE(r.contains("result"), r.dump());
  for (const auto& rec : r["result"]["records"])
    if (rec.value("key", "") == "inventory") out.push_back(rec);
  return out;
}

// Runs a function (process control, or an operator's line) to its end; returns the end record.
json runToEnd(server::Client& cl, const std::string& method, const json& params) {
  json r = call(cl, method, params);
  REQUIRE_MESSAGE(!r.contains("error"), r.dump());
  json end = waitEnd(cl, r["result"]["execution"].get<int64_t>(), 120);
  REQUIRE_MESSAGE(end.is_object(), ("no end of " + params.dump()));
  return end;
}

std::string readFile(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// The places of a device that hold a tube, by an inventory record's value.
std::vector<std::string> fullPlaces(const json& value, const std::string& device) {
  std::vector<std::string> out;
  const json& d = value["inventory"]["devices"][device];
  if (d.contains("places"))
    for (const auto& [place, tube] : d["places"].items()) out.push_back(place);
  return out;
}

// The exit code of a server whose start must fail: it ends by itself within 30 s, or is stopped
// and the result is -1.
int exitCodeOf(Child& c) {
  int status = 0;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(30);
  pid_t done = 0;
  while ((done = ::waitpid(c.pid, &status, WNOHANG)) == 0 && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  if (done != c.pid) {
    stopChild(c);
    return -1;
  }
  c.pid = -1;
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

// Appends a sample record `inventory` to the (stopped) server's journal, as a damaged one would read.
int64_t appendInventoryRecord(const std::string& journal, const std::string& value) {
  auto sm = state::StateMachine::open(journal, test::scriptSchema());
  REQUIRE_MESSAGE(sm.ok(), sm.error().message);
  auto seq = sm->recordSample("inventory", value);
  REQUIRE_MESSAGE(seq.ok(), seq.error().message);
  return *seq;
}

}  // namespace

TEST_CASE("a restarted serve starts from its journal's last inventory record, and a run after the restart works from it") {
  const std::string dir = tmpDir("restart-inventory");
  json builtIn, lastBefore;
  {
    Child c = spawnServer(dir, {"--tick", "0"});
    REQUIRE_MESSAGE(c.port != 0, c.output);
    Stopped guard{c};
    auto cl = connectTo(c, dir);
    const std::vector<json> atStart = inventoryRecords(*cl);
    REQUIRE(atStart.size() == 1);
    builtIn = atStart[0]["value"];
    CHECK(fullPlaces(builtIn, "freezer") == std::vector<std::string>{"slot1"});  // the built-in lab's earlier sample
    json end = runToEnd(*cl, "invoke", {{"function", "SampleManagement"}});
    REQUIRE_MESSAGE(end["status"] == "finished", end.dump());
    const std::vector<json> after = inventoryRecords(*cl);
    REQUIRE(after.size() > 1);
    lastBefore = after.back()["value"];
    CHECK(fullPlaces(lastBefore, "freezer") == std::vector<std::string>{"slot1", "slot2"});  // the new sample went to slot 2
    cl->close();
  }
  REQUIRE(lastBefore != builtIn);
  CHECK(readFile(dir + "/serve.err").find("labseq serve: inventory from the built-in inventory") != std::string::npos);

  std::filesystem::remove(dir + "/serve.err");
  Child again = spawnServer(dir, {"--tick", "0"});
  REQUIRE_MESSAGE(again.port != 0, (again.output + readFile(dir + "/serve.err")));
  Stopped guard{again};
  auto cl = connectTo(again, dir);
  const std::vector<json> records = inventoryRecords(*cl);
  REQUIRE(records.size() >= 2);
  const json& opening = records.back();  // what the restarted server journaled when it opened
  CHECK(opening["value"] == lastBefore);
  CHECK(opening["value"] != builtIn);
  const std::string err = readFile(dir + "/serve.err");
  const std::string said = "labseq serve: inventory from the journal (record seq " + std::to_string(records[records.size() - 2]["seq"].get<int64_t>()) + ", ";
  CHECK_MESSAGE(err.find(said) != std::string::npos, err);

  // A second run from there: the freezer's slots 1 and 2 are full by the journal, so the sample
  // goes to slot 3, and the racks' next tubes are taken (the lab and the robot agree on every place).
  json end = runToEnd(*cl, "invoke", {{"function", "SampleManagement"}});
  CHECK_MESSAGE(end["status"] == "finished", end.dump());
  const json last = inventoryRecords(*cl).back()["value"];
  CHECK(fullPlaces(last, "freezer") == std::vector<std::string>{"slot1", "slot2", "slot3"});
  CHECK(fullPlaces(last, "storage").size() + 2 == fullPlaces(builtIn, "storage").size());  // one tube per run
  cl->close();
}

TEST_CASE("on a restart, --inventory FILE wins over the journal: the technician says what the lab holds now") {
  const std::string dir = tmpDir("restart-inventory-file");
  {
    Child c = spawnServer(dir, {"--tick", "0"});
    REQUIRE_MESSAGE(c.port != 0, c.output);
    Stopped guard{c};
    auto cl = connectTo(c, dir);
    json end = runToEnd(*cl, "invoke", {{"function", "UnparkCharger"}});
    REQUIRE(end["status"] == "finished");
    end = runToEnd(*cl, "invoke", {{"function", "PickCedexCedex"}});
    REQUIRE(end["status"] == "finished");
    end = runToEnd(*cl, "invoke", {{"function", "PlaceCedexWaste"}});
    REQUIRE(end["status"] == "finished");
    CHECK(inventoryRecords(*cl).back()["value"]["inventory"]["devices"]["cedex"] == json{{"empty", true}});
    cl->close();
  }
  const std::string file = dir + "/monday.json";
  std::ofstream(file) << R"({"format": 1, "devices": {
    "storage": {"fill": {"type": "nunc"}}, "cedexstorage": {"fill": {"type": "cedex"}},
    "barcodestorage": {"fill": {"type": "nunc", "barcode": true}},
    "freezer": {"places": {"slot1": {"barcode": "BC900001", "contents": "supernatant"}, "slot4": {"barcode": "BC900004", "contents": "supernatant"}}},
    "cedex": {"places": {"disk": {"type": "cedex", "contents": "used"}}}}})";
  std::filesystem::remove(dir + "/serve.err");
  Child again = spawnServer(dir, {"--tick", "0", "--inventory", file});
  REQUIRE_MESSAGE(again.port != 0, (again.output + readFile(dir + "/serve.err")));
  Stopped guard{again};
  auto cl = connectTo(again, dir);
  const json opening = inventoryRecords(*cl).back()["value"];
  CHECK(fullPlaces(opening, "freezer") == std::vector<std::string>{"slot1", "slot4"});
  CHECK(opening["inventory"]["devices"]["freezer"]["places"]["slot4"]["barcode"] == "BC900004");
  CHECK(fullPlaces(opening, "cedex") == std::vector<std::string>{"disk"});  // the journal had it empty
  CHECK(readFile(dir + "/serve.err").find("labseq serve: inventory from " + file + "\n") != std::string::npos);
  cl->close();
}

TEST_CASE("a tube in the gripper at the stop: the restarted lab starts with it in the gripper, and the robot's inventory holds it") {
  const std::string dir = tmpDir("restart-inventory-held");
  json lastBefore;
  {
    Child c = spawnServer(dir, {"--tick", "0"});
    REQUIRE_MESSAGE(c.port != 0, c.output);
    Stopped guard{c};
    auto cl = connectTo(c, dir);
    REQUIRE(runToEnd(*cl, "invoke", {{"function", "UnparkCharger"}})["status"] == "finished");
    REQUIRE(runToEnd(*cl, "invoke", {{"function", "PickCedexCedex"}})["status"] == "finished");
    lastBefore = inventoryRecords(*cl).back()["value"];
    REQUIRE(lastBefore["gripper"].is_object());  // the CEDEX's used cup
    CHECK(lastBefore["gripper"]["type"] == "cedex");
    cl->close();
  }
  Child again = spawnServer(dir, {"--tick", "0"});
  REQUIRE_MESSAGE(again.port != 0, (again.output + readFile(dir + "/serve.err")));
  Stopped guard{again};
  auto cl = connectTo(again, dir);
  CHECK(inventoryRecords(*cl).back()["value"] == lastBefore);
  // The simulated lab really holds it: opening the gripper at the charger, over no place, drops it.
  json end = runToEnd(*cl, "exec", {{"source", "open"}});
  CHECK(end["status"] == "failed");
  CHECK_MESSAGE(end.dump().find("was released over no free place at charger: it fell") != std::string::npos, end.dump());
  CHECK(inventoryRecords(*cl).back()["value"]["gripper"].is_null());  // and the robot's inventory let go of it
  cl->close();
}

TEST_CASE("a last inventory record that is not an inventory: a clear error naming the journal, the seq and why, and nothing starts") {
  const std::string dir = tmpDir("restart-inventory-bad");
  {
    Child c = spawnServer(dir, {"--tick", "0"});
    REQUIRE_MESSAGE(c.port != 0, c.output);
    stopChild(c);
  }
  const std::string journal = dir + "/lab.journal";
  const int64_t seq = appendInventoryRecord(journal, R"({"inventory": {"format": 1, "devices": {"storage": {"emtpy": true}}}, "gripper": null})");
  const auto journalSize = [&] { return std::filesystem::file_size(journal) + (std::filesystem::exists(journal + "-wal") ? std::filesystem::file_size(journal + "-wal") : 0); };
  const auto sizeBefore = journalSize();
  std::filesystem::remove(dir + "/serve.err");
  Child again = spawnServer(dir, {"--tick", "0"});
  CHECK(again.port == 0);
  CHECK(exitCodeOf(again) == 2);  // (a server that started is stopped: -1)
  const std::string err = readFile(dir + "/serve.err");
  CHECK_MESSAGE(err.find("labseq serve: journal " + journal + ": the last inventory record (seq " + std::to_string(seq) + ", ") != std::string::npos, err);
  CHECK_MESSAGE(err.find("is not the robot's inventory: inventory.devices.storage: unknown key 'emtpy' (known: comment, empty, fill, places)") !=
                    std::string::npos,
                err);
  CHECK(err.find("--inventory FILE") != std::string::npos);
  CHECK(err.find("inventory from") == std::string::npos);  // nothing started
  CHECK(journalSize() == sizeBefore);                      // nothing was journaled

  // Not JSON of the record's shape: said so too; a gripper tube of no known type likewise.
  const int64_t seq2 = appendInventoryRecord(journal, R"({"inventory": {"format": 1, "devices": {}}, "gripper": {"type": "glass"}})");
  Child third = spawnServer(dir, {"--tick", "0"});
  CHECK(third.port == 0);
  CHECK(exitCodeOf(third) == 2);
  const std::string err2 = readFile(dir + "/serve.err");
  CHECK_MESSAGE(err2.find("the last inventory record (seq " + std::to_string(seq2) + ", ") != std::string::npos, err2);
  CHECK_MESSAGE(err2.find("gripper.type: is \"glass\"; a tube is \"nunc\" or \"cedex\"") != std::string::npos, err2);

  // The technician's --inventory FILE starts it all the same.
  const std::string file = dir + "/today.json";
  std::ofstream(file) << R"({"format": 1, "devices": {"storage": {"fill": {}}}})";
  Child fixed = spawnServer(dir, {"--tick", "0", "--inventory", file});
  CHECK_MESSAGE(fixed.port != 0, (fixed.output + readFile(dir + "/serve.err")));
  stopChild(fixed);
}
