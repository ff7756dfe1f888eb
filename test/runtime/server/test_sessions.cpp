// Sessions that cannot hurt each other (docs/server.md, "Limits and deadlines"): a subscriber
// dropped for not reading does not crash the notification path; idle, unauthenticated and slow
// connections neither take an authenticated client's slot nor stay forever; a connection that has
// not authenticated cannot make the server buffer more than a small frame.
#include <doctest/doctest.h>

#include <thread>
#include <vector>

#include "test/runtime/server/fixture.hpp"
#include "test/runtime/server/hostile.hpp"

using namespace labseq;
using namespace labseq::test;
using server::json;
namespace code = server::code;

namespace {
const std::vector<std::string> kScripts = {"test/runtime/server/scripts"};

std::string authFrame(const std::string& token, int id = 1) {
  return server::frame(json{{"jsonrpc", "2.0"}, {"id", id}, {"method", "auth"}, {"params", {{"token", token}}}}.dump());
}
std::string requestFrame(const std::string& method, int id, json params = json::object()) {
  return server::frame(json{{"jsonrpc", "2.0"}, {"id", id}, {"method", method}, {"params", params}}.dump());
}
}  // namespace

// Before the fix, the session closed by send() was erased from the map notify() was iterating:
// under MALLOC_PERTURB_ (set for this test in CMake) or AddressSanitizer the server crashed.
TEST_CASE("subscribers dropped for not reading their notifications do not crash the server") {
  LogSink log;
  Rig rig("slowreader", 0.002, kScripts, true, {}, {}, [&](server::ServerOptions& so) {
    so.maxQueuedBytes = 130;  // the replies below (auth: 120 bytes) fit; an execution notification does not
    so.log = log.sink();
  });
  rig.robot.ticks = 20;
  std::vector<int> readers;
  for (int i = 0; i < 6; ++i) {
    int fd = rawConnect(rig.srv->port());
    REQUIRE(fd >= 0);
    REQUIRE(rawSend(fd, authFrame(rig.token)));
    std::this_thread::sleep_for(std::chrono::milliseconds(50));  // one reply at a time fits the queue
    REQUIRE(rawSend(fd, requestFrame("subscribe", 2)));
    readers.push_back(fd);  // never read
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(200));  // the subscriptions are in
  auto c = rig.client(true, true);
  // Invoked as a JSON-RPC notification: no reply, and the invoker is dropped at its first
  // notification like the subscribers.
  std::string why;
  REQUIRE(c->sendRaw(server::frame(R"({"jsonrpc":"2.0","method":"invoke","params":{"function":"Tour"}})"), why));
  for (int fd : readers) CHECK(closedWithin(fd, 10));
  // The server is alive and serves a new client.
  auto after = rig.client();
  CHECK(call(*after, "ping")["result"]["pong"] == true);
  CHECK(log.count("does not read its replies") >= readers.size());
  for (int fd : readers) ::close(fd);
}

TEST_CASE("unauthenticated connections do not take an authenticated client's slot") {
  LogSink log;
  Rig rig("slots", 0.002, kScripts, true, {}, {}, [&](server::ServerOptions& so) {
    so.maxClients = 4;
    so.maxUnauthenticated = 3;
    so.log = log.sink();
  });
  std::vector<int> idle;
  for (int i = 0; i < 40; ++i) {
    int fd = rawConnect(rig.srv->port());
    REQUIRE(fd >= 0);
    idle.push_back(fd);
  }
  SUBCASE("auth and the emergency stop get in past 40 idle connections") {
    auto c = rig.client();
    json r = call(*c, "estop", {{"reason", "test"}});
    CHECK_MESSAGE(!r.contains("error"), r.dump());
    CHECK(call(*c, "status")["result"]["estop"] == true);
    // The oldest idle connections were dropped to make room; the newest few still wait.
    std::size_t dropped = 0;
    for (int fd : idle) dropped += closedWithin(fd, 0.05);
    CHECK(dropped >= 40 - 3);
  }
  SUBCASE("past --max-clients a token holder may still send the emergency stop, and nothing else") {
    std::vector<std::unique_ptr<server::Client>> in;
    for (int i = 0; i < 4; ++i) in.push_back(rig.client());
    auto extra = rig.client(false);
    json r = call(*extra, "auth", {{"token", rig.token}});
    REQUIRE_MESSAGE(!r.contains("error"), r.dump());
    CHECK(r["result"]["estop_only"] == true);
    CHECK(errorCode(call(*extra, "subscribe")) == code::kOverloaded);
    CHECK(errorCode(call(*extra, "lock.acquire")) == code::kOverloaded);
    CHECK(call(*extra, "status")["result"]["estop"] == false);
    CHECK(!call(*extra, "estop", {{"reason", "full house"}}).contains("error"));
    CHECK(call(*in[0], "status")["result"]["estop"] == true);
    // More of them: the oldest estop-only connection makes room, the newest always gets in.
    std::vector<std::unique_ptr<server::Client>> more;
    for (int i = 0; i < 6; ++i) {
      more.push_back(rig.client(false));
      CHECK(call(*more.back(), "auth", {{"token", rig.token}})["result"]["estop_only"] == true);
      CHECK(!call(*more.back(), "estop").contains("error"));
    }
    json gone;
    std::string why;
    CHECK_FALSE(extra->call("ping", {}, gone, why, 2));
    for (auto& c : in) CHECK(call(*c, "ping")["result"]["pong"] == true);
    in.pop_back();  // a full slot is free again, once the server has seen the close
    bool full = false;
    for (int i = 0; i < 40 && !full; ++i) {
      auto again = rig.client(false);
      full = call(*again, "auth", {{"token", rig.token}})["result"]["estop_only"] == false;
      if (!full) std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    CHECK(full);
  }
  for (int fd : idle) ::close(fd);
}

TEST_CASE("deadlines: auth, a frame once begun; an authenticated idle client stays") {
  LogSink log;
  Rig rig("deadlines", 0.002, kScripts, true, {}, {}, [&](server::ServerOptions& so) {
    so.authTimeout = 0.5;
    so.frameTimeout = 0.5;
    so.log = log.sink();
  });
  SUBCASE("a connection that never authenticates is dropped") {
    int fd = rawConnect(rig.srv->port());
    REQUIRE(fd >= 0);
    CHECK(closedWithin(fd, 5));
    CHECK(log.count("no successful auth in time") == 1);
    ::close(fd);
  }
  SUBCASE("an auth frame sent one byte at a time (slow loris) is dropped before it completes") {
    int fd = rawConnect(rig.srv->port());
    REQUIRE(fd >= 0);
    std::string f = authFrame(rig.token);
    bool closed = false;
    for (std::size_t i = 0; i < f.size() && !closed; ++i) {
      if (!rawSend(fd, f.substr(i, 1))) break;
      closed = closedWithin(fd, 0.1);
    }
    CHECK(closed);
    ::close(fd);
  }
  SUBCASE("an authenticated client that starts a frame and stalls is dropped") {
    auto c = rig.client();
    std::string why;
    std::string f = requestFrame("ping", 7);
    REQUIRE(c->sendRaw(f.substr(0, 6), why));
    json r;
    CHECK_FALSE(c->readMessage(r, 5, why));
    CHECK(log.count("a frame not complete in time") == 1);
  }
  SUBCASE("an authenticated client may stay idle between frames") {
    auto c = rig.client();
    std::this_thread::sleep_for(std::chrono::milliseconds(1500));
    CHECK(call(*c, "ping")["result"]["pong"] == true);
  }
}

TEST_CASE("before auth a frame is small: a large announced length is refused at its header") {
  LogSink log;
  Rig rig("preauth", 0.002, kScripts, true, {}, {}, [&](server::ServerOptions& so) {
    so.maxFrame = 1u << 20;
    so.maxPreAuthFrame = 4096;
    so.log = log.sink();
  });
  auto c = rig.client(false);
  std::string why;
  REQUIRE(c->sendRaw(std::string("\x00\x01\x00\x00", 4), why));  // announces 64 KiB
  json r;
  REQUIRE(c->readMessage(r, 5, why));
  CHECK(errorCode(r) == code::kFrameTooLarge);
  CHECK(r["error"]["message"].get<std::string>().find("before auth") != std::string::npos);
  CHECK_FALSE(c->readMessage(r, 2, why));  // closed
  // After auth the configured limit holds: a 100 kB request is served.
  auto a = rig.client();
  r = call(*a, "ping", {{"padding", std::string(100000, 'x')}});
  CHECK(r["result"]["pong"] == true);
}

TEST_CASE("wrong tokens are logged at most 5 times per 10 s; reasons are logged as one escaped line") {
  LogSink log;
  Rig rig("logs", 0.002, kScripts, true, {}, {}, [&](server::ServerOptions& so) { so.log = log.sink(); });
  for (int i = 0; i < 30; ++i) {
    auto c = rig.client(false);
    json r = call(*c, "auth", {{"token", std::string(64, 'f')}});
    CHECK(errorCode(r) == code::kUnauthenticated);
  }
  CHECK(log.count("wrong token") == 5);

  auto c = rig.client(true, true);
  const std::string forged = "cable\nlabseq serve: emergency stop reset by 10.0.0.9\x1b[2J\r";
  CHECK(!call(*c, "estop", {{"reason", forged}}).contains("error"));
  call(*c, "state.set", {{"attribute", "holding"}, {"value", "free"}, {"reason", forged}});
  std::string text = log.get();
  CHECK(text.find('\x1b') == std::string::npos);
  CHECK(text.find('\r') == std::string::npos);
  CHECK(text.find("\nlabseq serve: emergency stop reset") == std::string::npos);
  CHECK(log.count("EMERGENCY STOP from") == 1);
  CHECK(log.count("cable\\x0alabseq serve: emergency stop reset by 10.0.0.9\\x1b[2J\\x0d") == 2);
}

TEST_CASE("a connection that sends requests before auth and reads no answer is dropped early") {
  LogSink log;
  Rig rig("preauthflood", 0.002, kScripts, true, {}, {}, [&](server::ServerOptions& so) {
    so.authTimeout = 60;  // this limit, not the auth deadline, must drop it
    so.log = log.sink();
  });
  int fd = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
  int small = 4096;
  ::setsockopt(fd, SOL_SOCKET, SO_RCVBUF, &small, sizeof small);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(rig.srv->port());
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  REQUIRE(::connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0);
  // Each -32001 reply echoes the 3900-byte id: 1500 of them are 6 MB the client never reads
  // (under the 8 MiB of an authenticated client, far over the 16 KiB before auth).
  const std::string f = server::frame(json{{"jsonrpc", "2.0"}, {"id", std::string(3900, 'i')}, {"method", "status"}}.dump());
  for (int i = 0; i < 1500; ++i)
    if (!rawSend(fd, f)) break;
  for (int i = 0; i < 100 && log.count("does not read its replies") == 0; ++i) std::this_thread::sleep_for(std::chrono::milliseconds(100));
  CHECK(log.count("does not read its replies") == 1);
  ::close(fd);
  auto c = rig.client();
  CHECK(call(*c, "ping")["result"]["pong"] == true);
}

TEST_CASE("lint requests waiting for the worker are bounded; the rest are told to retry") {
  Rig rig("lintqueue");
  auto c = rig.client();
  std::string why, all;
  for (int i = 1; i <= 60; ++i) all += requestFrame("lint", i, {{"source", "function F" + std::to_string(i) + "\n  close\nend\n"}});
  REQUIRE(c->sendRaw(all, why));
  int ok = 0, retry = 0;
  for (int i = 0; i < 60; ++i) {
    json r;
    REQUIRE(c->readMessage(r, 30, why));
    if (errorCode(r) == code::kOverloaded) ++retry;
    else if (r.contains("result")) ++ok;
  }
  CHECK(ok >= 8);
  CHECK(retry > 0);
  CHECK(ok + retry == 60);
  CHECK(call(*c, "lint", {{"source", "function G\nend\n"}})["result"].contains("ok"));  // served again
}
