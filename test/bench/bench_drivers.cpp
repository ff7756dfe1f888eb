// The drivers' realtime-relevant figure: parsing one 541-beam LMDscandata telegram (LMS1xx,
// DIST1 + 8-bit RSSI1), which the SICK driver thread does for every scan (50 Hz).
#include <benchmark/benchmark.h>

#include <stdexcept>

#include "devices/platform/sick_lms_telegram.hpp"
#include "test/devices/drivers/lms_telegrams.hpp"

using namespace labseq;

static void parseLms1xxScan(benchmark::State& state) {
  const std::string body = test::scanBody(test::lms1xxScan(1));
  platform::LaserScan scan;
  platform::cola::ScanHeader header;
  for (auto _ : state) {
    const auto err = platform::cola::parseScanData(body, 20.0f, scan, header);
    if (err) throw std::runtime_error(err.why);
    benchmark::DoNotOptimize(scan.ranges.data());
  }
  state.counters["bytes"] = static_cast<double>(body.size());
  state.counters["beams"] = scan.count;
}
BENCHMARK(parseLms1xxScan)->Repetitions(5)->ReportAggregatesOnly(true);

BENCHMARK_MAIN();
