// labseq serve under hostile connections: N raw connections that never authenticate are kept
// open (each one the server drops is reopened at once): idle, sending an auth frame at one byte
// per second (slow loris), or announcing 1 MiB frames (refused at once, so reopened in a tight
// loop: a connection flood). Modes: idle, loris, big, mixed (half idle, half loris), all (a
// third of each). Meanwhile a real client
// connects, authenticates and sends the emergency stop, `rounds` times. Prints each round's
// latency (connect + auth + estop answered), the server's RSS before, during and after the
// attack, and how many hostile connections the server dropped. Then 100 authenticated clients
// each leave a 1 MiB frame 90 % sent and close: the server's RSS with them and after (the memory
// given back). With `tls` the server speaks TLS (a throw-away certificate from the openssl
// command) and the hostile connections never finish a handshake. Run from the repository root.
//   bench_server_hostile [connections=500] [rounds=20] [mode=mixed|idle|loris|big|all] [tls]
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <poll.h>
#include <string>
#include <thread>
#include <vector>

#include "test/runtime/server/child_server.hpp"
#include "test/runtime/server/hostile.hpp"

using namespace labseq;
using namespace labseq::test;
using Clock = std::chrono::steady_clock;

namespace {

struct Attacker {
  enum Kind { Idle, Loris, Big };
  struct Conn {
    int fd = -1;
    Kind kind = Idle;
    std::size_t sent = 0;
  };
  uint16_t port;
  std::string frame;  // what a slow loris trickles
  std::vector<Conn> conns;
  std::atomic<bool> stop{false};
  std::atomic<uint64_t> reopened{0};

  void open(Conn& c) {
    c.fd = rawConnect(port);
    c.sent = 0;
    if (c.fd >= 0 && c.kind == Big) {
      std::string head("\x00\x10\x00\x00", 4);  // 1 MiB announced
      rawSend(c.fd, head + std::string(60000, ' '));
    }
  }
  void run() {
    for (auto& c : conns) open(c);
    auto nextByte = Clock::now() + std::chrono::seconds(1);
    std::vector<pollfd> ps(conns.size());
    char buf[4096];
    while (!stop) {
      for (std::size_t i = 0; i < conns.size(); ++i) ps[i] = {conns[i].fd, POLLIN, 0};
      ::poll(ps.data(), ps.size(), 100);
      for (std::size_t i = 0; i < conns.size(); ++i) {
        auto& c = conns[i];
        bool gone = c.fd < 0;
        if (!gone && (ps[i].revents & (POLLIN | POLLHUP | POLLERR))) {
          ssize_t n = ::recv(c.fd, buf, sizeof buf, MSG_DONTWAIT);
          gone = n == 0 || (n < 0 && errno != EAGAIN);
        }
        if (gone) {
          if (c.fd >= 0) ::close(c.fd);
          open(c);
          ++reopened;
        }
      }
      if (Clock::now() >= nextByte) {  // one byte a second on each slow loris
        nextByte += std::chrono::seconds(1);
        for (auto& c : conns)
          if (c.kind == Loris && c.fd >= 0 && c.sent < frame.size() && rawSend(c.fd, frame.substr(c.sent, 1))) ++c.sent;
      }
    }
    for (auto& c : conns)
      if (c.fd >= 0) ::close(c.fd);
  }
};

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<std::size_t>(q * static_cast<double>(v.size())))];
}

}  // namespace

int main(int argc, char** argv) {
  int connections = argc > 1 ? std::atoi(argv[1]) : 500;
  int rounds = argc > 2 ? std::atoi(argv[2]) : 20;
  std::string mode = argc > 3 ? argv[3] : "mixed";
  const bool tls = argc > 4 && std::string(argv[4]) == "tls";
  std::string why;
  server::ClientTls clientTls;
  std::string cert, key;
  if (tls) {
    std::string dir = tmpDir("bench-hostile-cert");
    cert = dir + "/cert.pem", key = dir + "/key.pem";
    std::string cmd = "openssl req -x509 -newkey rsa:2048 -nodes -keyout " + key + " -out " + cert +
                      " -days 2 -subj /CN=localhost -addext subjectAltName=IP:127.0.0.1 >/dev/null 2>&1";
    if (std::system(cmd.c_str()) != 0) {
      std::fprintf(stderr, "bench_server_hostile: cannot make a certificate with openssl\n");
      return 1;
    }
    clientTls.enabled = true;
    clientTls.caFile = cert;
  }
  ChildServer child;
  auto tune = [](server::ServerOptions& so) { so.maxFrame = server::kDefaultMaxFrame; };  // the Rig's is 4 KiB
  if (!child.start("bench-hostile", why, tune, !tls, cert, key)) {
    std::fprintf(stderr, "bench_server_hostile: %s\n", why.c_str());
    return 1;
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  const double rssIdle = child.rssMiB();

  Attacker att;
  att.port = child.port;
  att.frame = server::frame(R"({"jsonrpc":"2.0","id":1,"method":"auth","params":{"token":")" + std::string(64, '0') + R"("}})");
  for (int i = 0; i < connections; ++i) {
    Attacker::Kind k = mode == "idle" ? Attacker::Idle : mode == "loris" ? Attacker::Loris : mode == "big" ? Attacker::Big
                       : mode == "all"                                                                   ? static_cast<Attacker::Kind>(i % 3)
                                                                                                         : static_cast<Attacker::Kind>(i % 2);
    att.conns.push_back({-1, k, 0});
  }
  std::thread t([&] { att.run(); });
  std::this_thread::sleep_for(std::chrono::seconds(3));  // the attack is established

  std::vector<double> lat;
  double rssPeak = 0;
  int failures = 0;
  for (int i = 0; i < rounds; ++i) {
    auto t0 = Clock::now();
    server::Client c;
    json r;
    bool ok = c.connect("127.0.0.1", child.port, why, clientTls) && c.login(child.token, why) && c.call("estop", {{"reason", "bench"}}, r, why, 10) &&
              !r.contains("error");
    double ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
    if (!ok) {
      ++failures;
      std::printf("  round %2d: FAILED after %.1f ms: %s\n", i + 1, ms, why.c_str());
    } else {
      lat.push_back(ms);
      std::printf("  round %2d: connect + auth + estop answered in %.2f ms\n", i + 1, ms);
    }
    rssPeak = std::max(rssPeak, child.rssMiB());
    std::this_thread::sleep_for(std::chrono::milliseconds(250));
  }
  const uint64_t reopened = att.reopened;
  att.stop = true;
  t.join();
  std::this_thread::sleep_for(std::chrono::seconds(2));  // the server sees the closes and trims
  const double rssAfter = child.rssMiB();

  // Authenticated clients may send large frames: 100 of them leave one 90 % sent, then close.
  std::vector<std::unique_ptr<server::Client>> big;
  const std::string partial = std::string("\x00\x10\x00\x00", 4) + std::string(900000, ' ');
  for (int i = 0; i < 100; ++i) {
    auto c = std::make_unique<server::Client>();
    if (!c->connect("127.0.0.1", child.port, why, clientTls) || !c->login(child.token, why) || !c->sendRaw(partial, why)) {
      std::fprintf(stderr, "bench_server_hostile: large-frame client %d: %s\n", i, why.c_str());
      return 1;
    }
    big.push_back(std::move(c));
  }
  std::this_thread::sleep_for(std::chrono::seconds(1));
  const double rssBig = child.rssMiB();
  big.clear();
  std::this_thread::sleep_for(std::chrono::seconds(2));
  const double rssBigAfter = child.rssMiB();

  std::printf("bench_server_hostile: %d hostile connections (%s) kept open against a %s server (%d rounds)\n", connections, mode.c_str(),
              tls ? "TLS" : "plain-TCP", rounds);
  std::printf("  auth + estop: %zu/%d answered, p50 %.2f ms, max %.2f ms, under 100 ms: %zu\n", lat.size(), rounds, percentile(lat, 0.5),
              lat.empty() ? 0.0 : *std::max_element(lat.begin(), lat.end()),
              static_cast<std::size_t>(std::count_if(lat.begin(), lat.end(), [](double v) { return v < 100; })));
  std::printf("  hostile connections dropped by the server and reopened: %llu\n", static_cast<unsigned long long>(reopened));
  std::printf("  server RSS: %.1f MiB idle, %.1f MiB peak under attack, %.1f MiB 2 s after the attack ended\n", rssIdle, rssPeak, rssAfter);
  std::printf("  server RSS: %.1f MiB with 100 authenticated clients holding 0.9 MiB of a frame each, %.1f MiB 2 s after they closed\n", rssBig,
              rssBigAfter);
  bool allFast = failures == 0 && std::all_of(lat.begin(), lat.end(), [](double v) { return v < 100; });
  return allFast ? 0 : 1;
}
