// labseq serve, long run: C clients poll `status` at H Hz each for M minutes. Prints the server's
// RSS every 10 s (it should be flat after the first minute), the status latency per minute and
// overall (p50, p99, max). The server runs in a child process, so the RSS is the server's alone.
// The server's --max-clients is set to C. Run from the repository root.
//   bench_server_soak [--clients 200] [--hz 10] [--minutes 10]
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "test/runtime/server/child_server.hpp"

using namespace labseq;
using namespace labseq::test;
using Clock = std::chrono::steady_clock;

namespace {
double percentile(std::vector<double>& v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<std::size_t>(q * static_cast<double>(v.size())))];
}
}  // namespace

int main(int argc, char** argv) {
  int clients = 200;
  double hz = 10, minutes = 10;
  for (int i = 1; i + 1 < argc; i += 2) {
    if (!std::strcmp(argv[i], "--clients")) clients = std::atoi(argv[i + 1]);
    else if (!std::strcmp(argv[i], "--hz")) hz = std::atof(argv[i + 1]);
    else if (!std::strcmp(argv[i], "--minutes")) minutes = std::atof(argv[i + 1]);
    else {
      std::fprintf(stderr, "bench_server_soak: unknown option %s\n", argv[i]);
      return 2;
    }
  }
  ChildServer child;
  std::string why;
  if (!child.start("bench-soak", why, [&](server::ServerOptions& so) { so.maxClients = static_cast<std::size_t>(clients); })) {
    std::fprintf(stderr, "bench_server_soak: %s\n", why.c_str());
    return 1;
  }
  const int buckets = std::max(1, static_cast<int>(minutes + 0.999));
  std::vector<std::unique_ptr<server::Client>> cs;
  for (int i = 0; i < clients; ++i) {
    auto c = std::make_unique<server::Client>();
    if (!c->connect("127.0.0.1", child.port, why) || !c->login(child.token, why)) {
      std::fprintf(stderr, "bench_server_soak: client %d: %s\n", i, why.c_str());
      return 1;
    }
    cs.push_back(std::move(c));
  }
  std::printf("bench_server_soak: %d clients x %.0f Hz status for %.1f min, server RSS %.1f MiB after connecting\n", clients, hz, minutes, child.rssMiB());
  std::fflush(stdout);
  // lat[minute][client] so that the threads never share a vector.
  std::vector<std::vector<std::vector<double>>> lat(static_cast<std::size_t>(buckets), std::vector<std::vector<double>>(static_cast<std::size_t>(clients)));
  std::atomic<uint64_t> sent{0}, failed{0};
  const auto t0 = Clock::now();
  const auto end = t0 + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(minutes * 60));
  const auto period = std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(1.0 / hz));
  std::vector<std::thread> ts;
  for (int i = 0; i < clients; ++i)
    ts.emplace_back([&, i] {
      auto next = t0 + period * i / clients;
      while (Clock::now() < end) {
        std::this_thread::sleep_until(next);
        next += period;
        auto a = Clock::now();
        json r;
        std::string w;
        ++sent;
        if (!cs[static_cast<std::size_t>(i)]->call("status", json::object(), r, w, 5) || r.contains("error")) {
          ++failed;
          continue;
        }
        auto minute = static_cast<std::size_t>(std::chrono::duration<double>(a - t0).count() / 60);
        lat[std::min(minute, lat.size() - 1)][static_cast<std::size_t>(i)].push_back(std::chrono::duration<double, std::milli>(Clock::now() - a).count());
      }
    });
  std::vector<std::pair<double, double>> rss;  // (s, MiB)
  while (Clock::now() < end) {
    std::this_thread::sleep_for(std::chrono::seconds(10));
    double s = std::chrono::duration<double>(Clock::now() - t0).count();
    rss.emplace_back(s, child.rssMiB());
    std::printf("  t=%4.0f s  server RSS %.2f MiB\n", s, rss.back().second);
    std::fflush(stdout);
  }
  for (auto& t : ts) t.join();
  std::vector<double> all;
  for (int m = 0; m < buckets; ++m) {
    std::vector<double> v;
    for (auto& c : lat[static_cast<std::size_t>(m)]) v.insert(v.end(), c.begin(), c.end());
    all.insert(all.end(), v.begin(), v.end());
    double mx = v.empty() ? 0 : *std::max_element(v.begin(), v.end());
    std::printf("  minute %2d: %zu answers, p50 %.3f ms, p99 %.3f ms, max %.2f ms\n", m + 1, v.size(), percentile(v, 0.5), percentile(v, 0.99), mx);
  }
  double lo = 1e9, hi = 0;
  for (auto& [s, mib] : rss)
    if (s >= 60) lo = std::min(lo, mib), hi = std::max(hi, mib);
  const double p50 = percentile(all, 0.5), p99 = percentile(all, 0.99);  // sorts `all`
  std::printf("  requests %llu, failed %llu; status latency overall p50 %.3f ms, p99 %.3f ms, max %.2f ms\n", static_cast<unsigned long long>(sent.load()),
              static_cast<unsigned long long>(failed.load()), p50, p99, all.empty() ? 0.0 : all.back());
  if (hi > 0) std::printf("  server RSS after the first minute: min %.2f MiB, max %.2f MiB (spread %.2f MiB)\n", lo, hi, hi - lo);
  return failed == 0 ? 0 : 1;
}
