// The framing, the request parser, the rings and the token file, without any network.
#include <doctest/doctest.h>

#include <filesystem>
#include <fstream>
#include <sys/stat.h>
#include <thread>
#include <vector>

#include "test/runtime/server/fixture.hpp"
#include "runtime/server/protocol.hpp"
#include "runtime/control/mpsc_ring.hpp"

using namespace labseq::server;

TEST_CASE("frames: split across reads, several in one read, over the limit, empty") {
  FrameReader r(100);
  std::string a = frame(R"({"x":1})"), b = frame(R"({"y":2})");
  std::string all = a + b, out;
  r.feed(all.data(), 3);
  CHECK(r.next(out) == FrameReader::Result::NeedMore);
  r.feed(all.data() + 3, all.size() - 3);
  REQUIRE(r.next(out) == FrameReader::Result::Frame);
  CHECK(out == R"({"x":1})");
  REQUIRE(r.next(out) == FrameReader::Result::Frame);
  CHECK(out == R"({"y":2})");
  CHECK(r.next(out) == FrameReader::Result::NeedMore);
  FrameReader big(100);
  std::string f = frame(std::string(101, 'x'));
  big.feed(f.data(), 4);
  CHECK(big.next(out) == FrameReader::Result::TooLarge);
  CHECK(big.announced() == 101);
  FrameReader empty(100);
  std::string z(4, '\0');
  empty.feed(z.data(), 4);
  CHECK(empty.next(out) == FrameReader::Result::Empty);
}

TEST_CASE("requests: JSON-RPC 2.0 validation gives the standard codes") {
  Request r;
  RpcError e;
  json id;
  CHECK_FALSE(parseRequest("{not json", r, e, id));
  CHECK(e.code == code::kParseError);
  CHECK_FALSE(parseRequest(R"([{"jsonrpc":"2.0","id":1,"method":"ping"}])", r, e, id));
  CHECK(e.code == code::kInvalidRequest);
  CHECK_FALSE(parseRequest(R"({"jsonrpc":"1.0","id":1,"method":"ping"})", r, e, id));
  CHECK(e.code == code::kInvalidRequest);
  CHECK(id == 1);
  CHECK_FALSE(parseRequest(R"({"jsonrpc":"2.0","id":{"a":1},"method":"ping"})", r, e, id));
  CHECK(e.code == code::kInvalidRequest);
  CHECK_FALSE(parseRequest(R"({"jsonrpc":"2.0","id":2,"method":7})", r, e, id));
  CHECK(e.code == code::kInvalidRequest);
  CHECK_FALSE(parseRequest(R"({"jsonrpc":"2.0","id":3,"method":"invoke","params":[1,2]})", r, e, id));
  CHECK(e.code == code::kInvalidParams);
  CHECK(id == 3);
  REQUIRE(parseRequest(R"({"jsonrpc":"2.0","id":"a","method":"invoke","params":{"function":"Tour"}})", r, e, id));
  CHECK(r.method == "invoke");
  CHECK_FALSE(r.notification);
  REQUIRE(parseRequest(R"({"jsonrpc":"2.0","method":"ping"})", r, e, id));
  CHECK(r.notification);
  std::string s;
  CHECK_FALSE(paramString(json{{"function", 5}}, "function", s, e));
  CHECK(e.code == code::kInvalidParams);
  CHECK(e.message.find("'function' must be a string") != std::string::npos);
  std::vector<std::string> v;
  CHECK_FALSE(paramStrings(json{{"args", {"a", 1}}}, "args", v, e));
}

TEST_CASE("secretEquals compares the whole secret") {
  CHECK(secretEquals("abcdef", "abcdef"));
  CHECK_FALSE(secretEquals("abcdeg", "abcdef"));
  CHECK_FALSE(secretEquals("abc", "abcdef"));
  CHECK_FALSE(secretEquals("abcdefg", "abcdef"));
  CHECK_FALSE(secretEquals("", "abcdef"));
}

TEST_CASE("MPSC ring: every item arrives once, in order per producer") {
  labseq::control::MpscRing<std::pair<int, int>, 128> mpsc;
  constexpr int P = 4, N = 20000;
  std::vector<std::thread> ps;
  for (int p = 0; p < P; ++p)
    ps.emplace_back([&, p] {
      for (int i = 0; i < N; ++i)
        while (!mpsc.push({p, i})) std::this_thread::yield();
    });
  std::vector<int> next(P, 0);
  int count = 0;
  bool ordered = true;
  while (count < P * N) {
    std::pair<int, int> v;
    if (!mpsc.pop(v)) {
      std::this_thread::yield();
      continue;
    }
    ordered = ordered && v.second == next[v.first];
    next[v.first] = v.second + 1;
    ++count;
  }
  for (auto& t : ps) t.join();
  CHECK(ordered);
  std::pair<int, int> extra;
  CHECK_FALSE(mpsc.pop(extra));
  labseq::control::MpscRing<int, 4> small;
  for (int i = 0; i < 4; ++i) CHECK(small.push(int(i)));
  CHECK_FALSE(small.push(9));
}

TEST_CASE("token file: created 0600 at first start, read back, refused when others can read it") {
  std::string dir = labseq::test::tmpDir("token");
  std::string path = dir + "/server.token", tok, why;
  bool created = false;
  REQUIRE(loadOrCreateToken(path, tok, why, &created));
  CHECK(created);
  CHECK(tok.size() == 64);
  struct stat st {};
  REQUIRE(::stat(path.c_str(), &st) == 0);
  CHECK((st.st_mode & 0777) == 0600);
  std::string again;
  REQUIRE(loadOrCreateToken(path, again, why, &created));
  CHECK_FALSE(created);
  CHECK(again == tok);
  ::chmod(path.c_str(), 0644);
  CHECK_FALSE(loadOrCreateToken(path, again, why));
  CHECK(why.find("readable or writable by others") != std::string::npos);
}
