// The pieces behind the transport limits: the frame reader gives back a buffer grown by a large
// frame; the log limiter lets a burst through, counts the rest and reports the count once;
// lint's `path` is confined to the database roots.
#include <doctest/doctest.h>

#include <filesystem>

#include "builtins/standard.hpp"
#include "runtime/server/log_limit.hpp"
#include "runtime/server/protocol.hpp"
#include "runtime/server/server.hpp"
#include "test/runtime/server/fixture.hpp"

using namespace labseq;
using namespace labseq::test;
using server::json;
namespace code = server::code;

TEST_CASE("FrameReader: a large frame's buffer is given back once it has been read") {
  server::FrameReader r(1u << 20);
  std::string big = server::frame(std::string(500000, 'x'));
  r.feed(big.data(), big.size());
  std::string out;
  CHECK(r.next(out) == server::FrameReader::Result::Frame);
  CHECK(out.size() == 500000);
  CHECK(r.buffered() == 0);
  CHECK(r.capacity() <= server::FrameReader::kKeptCapacity);
  // The limit can be raised (after auth) and lowered.
  r.setLimit(10);
  std::string f = server::frame("01234567890");
  r.feed(f.data(), f.size());
  CHECK(r.next(out) == server::FrameReader::Result::TooLarge);
}

TEST_CASE("LogLimiter: a burst, then counted, then one summary per window") {
  using Clock = server::LogLimiter::Clock;
  server::LogLimiter l(3, std::chrono::seconds(10));
  auto t = Clock::now();
  std::string latest;
  for (int i = 0; i < 3; ++i) CHECK(l.allow(t, "a"));
  CHECK_FALSE(l.allow(t, "b"));
  CHECK_FALSE(l.allow(t + std::chrono::seconds(1), "c"));
  CHECK(l.takeSuppressed(t + std::chrono::seconds(5), latest) == 0);  // the window is not over
  CHECK(l.takeSuppressed(t + std::chrono::seconds(11), latest) == 2);
  CHECK(latest == "c");
  CHECK(l.takeSuppressed(t + std::chrono::seconds(12), latest) == 0);  // reported once
  CHECK(l.allow(t + std::chrono::seconds(12), "d"));                    // a new window
}

TEST_CASE("lint: path is confined to the database roots") {
  const std::vector<std::string> roots = {"test/runtime/server/scripts"};
  std::string why;
  CHECK(server::insideRoots(roots, "test/runtime/server/scripts/test.seq", why));
  CHECK(server::insideRoots(roots, "test/runtime/server/scripts/new.seq", why));  // a file to be added
  CHECK(server::insideRoots(roots, "test/runtime/server/../server/scripts/test.seq", why));
  for (const char* bad : {"..", ".", "test/runtime/server/scripts", "test/runtime/server/scripts/../test_server.cpp",
                          "test/runtime/server/scripts/../../x.seq", "/etc/passwd", "/tmp/x.seq", "scripts/../test/x.seq"}) {
    CHECK_MESSAGE(!server::insideRoots(roots, bad, why), bad);
  }
  CHECK(why.find("outside the script database") != std::string::npos);

  // Over the protocol: refused with -32602 and nothing else is linted; inside, the diagnostics.
  Rig rig("lintpath");
  auto c = rig.client();
  for (const char* bad : {"..", "../../..", "/etc/passwd", "test/runtime/server/scripts/../../../stdlib/x.seq"}) {
    json r = call(*c, "lint", {{"source", "function F\nend\n"}, {"path", bad}});
    CHECK_MESSAGE(errorCode(r) == code::kInvalidParams, bad);
  }
  json r = call(*c, "lint", {{"source", "function Extra\n  close\nend\n"}, {"path", "test/runtime/server/scripts/extra.seq"}});
  REQUIRE_MESSAGE(!r.contains("error"), r.dump());
  CHECK(r["result"]["ok"] == true);
  for (auto& d : r["result"]["diagnostics"])
    CHECK(d.value("file", "").find("test/runtime/server/scripts") != std::string::npos);
  // The library function refuses too.
  json direct = server::lintSource(roots, rig.engine->builtins(), "function F\nend\n", "..");
  CHECK(direct["ok"] == false);
  CHECK(direct["error"].get<std::string>().find("not the name of a .seq file") != std::string::npos);
}
