#pragma once
// The load run shared by the test and the benchmark.
#include <algorithm>
#include <atomic>
#include <thread>
#include <vector>

#include "test/runtime/server/fixture.hpp"

namespace labseq::test {

struct LoadResult {
  std::size_t sent = 0, answered = 0, errors = 0;
  double p50 = 0, p99 = 0, max = 0;
  uint64_t runningTicks = 0, motionTicks = 0, misses = 0, maxWorkUs = 0, boundaryTicks = 0, boundaryOverruns = 0, maxBoundaryWorkUs = 0;
  std::size_t journalSent = 0, journalAnswered = 0, journalErrors = 0;  // the observers' journal requests
  uint64_t boundaryP999Us = 0, motionP999Us = 0;                       // 99.9th percentile of tick work during the run
};

// The window's counts: `after` minus `before`, per bucket.
inline std::vector<uint64_t> histogramSince(const std::vector<uint64_t>& before, const std::vector<uint64_t>& after) {
  std::vector<uint64_t> d(after.size());
  for (std::size_t i = 0; i < after.size(); ++i) d[i] = after[i] - before[i];
  return d;
}

inline std::unique_ptr<server::Client> connectTo(uint16_t port, const std::string& token, bool lock) {
  auto c = std::make_unique<server::Client>();
  std::string why;
  if (!c->connect("127.0.0.1", port, why) || !c->login(token, why, lock)) throw std::runtime_error(why);
  return c;
}

// Invokes `function` and polls status from `clients` clients at `hz` each for `seconds`, while
// `observers` more clients (without the lock) request `journal` (`journalLimit` records) as fast as they can.
inline LoadResult runLoad(control::Engine& engine, uint16_t port, const std::string& token, const std::string& function, int clients,
                          double hz, double seconds, int observers = 0, int journalLimit = 50) {
  auto control = connectTo(port, token, true);
  std::vector<std::unique_ptr<server::Client>> cs, obs;
  for (int i = 0; i < clients; ++i) cs.push_back(connectTo(port, token, false));
  for (int i = 0; i < observers; ++i) obs.push_back(connectTo(port, token, false));
  const auto& st = engine.stats();
  uint64_t ticks0 = st.runningTicks, miss0 = st.misses, motion0 = st.motionTicks, bt0 = st.boundaryTicks, bo0 = st.boundaryOverruns;
  const auto bw0 = st.boundaryWork.snapshot(), mw0 = st.motionWork.snapshot();
  json r = call(*control, "invoke", {{"function", function}});
  if (r.contains("error")) throw std::runtime_error(r.dump());
  std::atomic<std::size_t> sent{0}, answered{0}, errors{0};
  std::vector<std::vector<double>> lat(static_cast<std::size_t>(clients));
  std::vector<std::thread> ts;
  const auto period = std::chrono::duration<double>(1.0 / hz);
  const auto t0 = std::chrono::steady_clock::now();
  for (int i = 0; i < clients; ++i)
    ts.emplace_back([&, i] {
      auto next = t0 + std::chrono::duration_cast<std::chrono::steady_clock::duration>(period * (double(i) / clients));
      while (std::chrono::steady_clock::now() - t0 < std::chrono::duration<double>(seconds)) {
        std::this_thread::sleep_until(next);
        next += std::chrono::duration_cast<std::chrono::steady_clock::duration>(period);
        ++sent;
        auto a = std::chrono::steady_clock::now();
        json resp;
        std::string why;
        if (cs[static_cast<std::size_t>(i)]->call("status", json::object(), resp, why, 5)) {
          ++answered;
          if (resp.contains("error") || !resp["result"].contains("state")) ++errors;
          lat[static_cast<std::size_t>(i)].push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - a).count());
        }
      }
    });
  std::atomic<std::size_t> jSent{0}, jAnswered{0}, jErrors{0};
  for (int i = 0; i < observers; ++i)
    ts.emplace_back([&, i] {
      while (std::chrono::steady_clock::now() - t0 < std::chrono::duration<double>(seconds)) {
        ++jSent;
        json resp;
        std::string why;
        if (!obs[static_cast<std::size_t>(i)]->call("journal", {{"limit", journalLimit}}, resp, why, 5)) continue;
        ++jAnswered;
        if (resp.contains("error") || !resp["result"]["records"].is_array()) ++jErrors;
      }
    });
  for (auto& t : ts) t.join();
  const auto bw1 = st.boundaryWork.snapshot(), mw1 = st.motionWork.snapshot();
  uint64_t ticksDuring = st.runningTicks - ticks0, missDuring = st.misses - miss0, motionDuring = st.motionTicks - motion0,
           btDuring = st.boundaryTicks - bt0, boDuring = st.boundaryOverruns - bo0;
  call(*control, "abort", {{"reason", "load run over"}});
  LoadResult res;
  res.sent = sent;
  res.answered = answered;
  res.errors = errors;
  std::vector<double> all;
  for (auto& v : lat) all.insert(all.end(), v.begin(), v.end());
  std::sort(all.begin(), all.end());
  if (!all.empty()) {
    res.p50 = all[all.size() / 2];
    res.p99 = all[std::min(all.size() - 1, all.size() * 99 / 100)];
    res.max = all.back();
  }
  res.runningTicks = ticksDuring;
  res.misses = missDuring;
  res.maxWorkUs = st.maxWorkUs;
  res.motionTicks = motionDuring;
  res.boundaryTicks = btDuring;
  res.boundaryOverruns = boDuring;
  res.maxBoundaryWorkUs = st.maxBoundaryWorkUs;
  res.journalSent = jSent;
  res.journalAnswered = jAnswered;
  res.journalErrors = jErrors;
  res.boundaryP999Us = control::percentileUs(histogramSince(bw0, bw1), 0.999);
  res.motionP999Us = control::percentileUs(histogramSince(mw0, mw1), 0.999);
  return res;
}

}  // namespace labseq::test
