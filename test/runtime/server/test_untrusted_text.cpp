// Text the server did not write itself: a script's long message or fail reason in a language with
// multi-byte characters, journal records of another shape, a script folder with a looping link.
// Each reaches the journal and the clients as valid JSON, and none stops the server.
#include <doctest/doctest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "builtins/standard.hpp"
#include "runtime/database.hpp"
#include "runtime/journaled_gate.hpp"
#include "runtime/state/state_machine.hpp"
#include "test/runtime/server/fixture.hpp"

using namespace labseq;
using namespace labseq::test;

namespace {

std::string repeat(const std::string& s, int n) {
  std::string out;
  for (int i = 0; i < n; ++i) out += s;
  return out;
}

// Whole UTF-8 characters only, and no U+FFFD: a cut text was cut between characters, so the
// server's JSON had nothing to replace.
bool wholeCharacters(const std::string& s) {
  if (s.find("\xef\xbf\xbd") != std::string::npos) return false;
  return !json::parse("\"" + s + "\"", nullptr, false).is_discarded();
}

json journalRows(server::Client& c, const std::string& kind) { return call(c, "journal", {{"kind", kind}, {"limit", 200}})["result"]["records"]; }

}  // namespace

TEST_CASE("a long message and a long fail reason in two-byte characters are cut between characters, in the journal and for the client") {
  Rig rig("longtext");
  auto c = rig.client(true, true);
  const std::string e = "\xc3\xa9";  // é: the 239-byte message and 511-byte error buffers end inside one
  json r = call(*c, "exec", {{"source", "message \"" + repeat(e, 150) + "\""}});
  REQUIRE_MESSAGE(!r.contains("error"), r.dump());
  json end = waitEnd(*c, r["result"]["execution"].get<int64_t>());
  REQUIRE(end.is_object());
  CHECK(end["status"] == "finished");

  r = call(*c, "exec", {{"source", "fail \"" + repeat(e, 300) + "\""}});
  REQUIRE_MESSAGE(!r.contains("error"), r.dump());
  end = waitEnd(*c, r["result"]["execution"].get<int64_t>());
  REQUIRE(end.is_object());
  CHECK(end["status"] == "failed");
  const std::string reason = end["error"]["message"].get<std::string>();
  CHECK(reason.find("fail: " + repeat(e, 200)) != std::string::npos);
  CHECK_MESSAGE(wholeCharacters(reason), reason);

  bool sawMessage = false;
  for (const json& row : journalRows(*c, "sample")) {
    if (row.value("key", "") != "host.message") continue;
    const std::string text = row["value"]["text"].get<std::string>();
    CHECK(text == repeat(e, 119));  // 238 of the 239 bytes: the 120th character does not fit
    sawMessage = true;
  }
  CHECK(sawMessage);
  // The server went on: the next invocation runs.
  r = call(*c, "invoke", {{"function", "Grab"}});
  REQUIRE_MESSAGE(!r.contains("error"), r.dump());
  CHECK(waitEnd(*c, r["result"]["execution"].get<int64_t>())["status"] == "finished");
}

TEST_CASE("a restart over execution records of another shape starts, and shows what it can read of them") {
  const std::string name = "oddrecords";
  {
    Rig first(name);
    auto c = first.client(true, true);
    json r = call(*c, "invoke", {{"function", "Grab"}});
    REQUIRE(!r.contains("error"));
    REQUIRE(waitEnd(*c, r["result"]["execution"].get<int64_t>()).is_object());
  }
  const std::string dir = std::string(LABSEQ_SERVER_TEST_TMP) + "/" + name + "-" + std::to_string(::getpid());
  int64_t oddStart = 0;
  {
    vm::BuiltinTable table;
    builtins::registerStandard(table, nullptr);
    Database db({"test/runtime/server/scripts"}, table, ChangeDetection::StatEveryFile);
    db.refresh();
    REQUIRE(db.lastGood());
    auto schema = schemaOf(*db.lastGood());
    REQUIRE(schema.ok());
    auto sm = state::StateMachine::open(dir + "/journal", *schema);
    REQUIRE_MESSAGE(sm.ok(), sm.error().message);
    // As another version or a hand's edit may have left them: every field of the wrong type.
    for (const char* odd : {R"({"event": 1})", R"({"event": "end", "execution": "7"})", R"({"event": "end", "execution": null})", R"([1, 2])"})
      REQUIRE(sm->recordSample("host.execution", odd).ok());
    auto seq = sm->recordSample("host.execution", R"({"event": "start", "function": 12, "args": "x"})");
    REQUIRE(seq.ok());
    oddStart = *seq;
    REQUIRE(sm->recordSample("host.execution", R"({"event": "end", "execution": )" + std::to_string(oddStart) +
                                                    R"(, "outcome": 3, "error": "it broke", "seconds": 1.5})")
                .ok());
    REQUIRE(sm->recordSample("host.measured", R"({"transforms": [[0, 0, 0, 1, 0, 0, 0]]})").ok());
  }
  Rig again(name, 0.002, {"test/runtime/server/scripts"}, true, {}, {}, {}, {.reopen = true});
  auto c = again.client(true, true);
  json x = call(*c, "execution.get", {{"execution", oddStart}});
  REQUIRE_MESSAGE(!x.contains("error"), x.dump());
  CHECK(x["result"]["function"] == "");             // not a name: shown as none
  CHECK(x["result"]["status"] == "finished");       // an outcome that is not a word: the default
  CHECK(x["result"]["error"]["message"] == "it broke");  // an error given as text keeps its words
  json r = call(*c, "invoke", {{"function", "Drop"}});  // the first server's Grab left a tube in the gripper
  REQUIRE_MESSAGE(!r.contains("error"), r.dump());
  CHECK(waitEnd(*c, r["result"]["execution"].get<int64_t>())["status"] == "finished");
}

TEST_CASE("lint over a script folder with a link that loops skips the link") {
  const std::string db = tmpDir("looplink");
  std::filesystem::copy("test/runtime/server/scripts/test.seq", db + "/test.seq");
  std::filesystem::create_symlink("loop.seq", db + "/loop.seq");  // loop.seq -> loop.seq
  std::filesystem::create_directory(db + "/sub");
  std::filesystem::create_symlink("../sub", db + "/sub/again");  // a folder that leads to itself
  Rig rig("looplink-rig", 0.002, {db});
  auto c = rig.client();
  json r = call(*c, "lint", {{"source", "function Extra\n  call Drive\nend\n"}});
  REQUIRE_MESSAGE(r.contains("result"), r.dump());
  CHECK(r["result"]["ok"] == true);
  CHECK(call(*c, "ping")["result"].is_object());  // the server is still there
}
