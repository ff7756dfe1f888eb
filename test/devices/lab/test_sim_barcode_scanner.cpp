// The simulated barcode scanner behind robot::BarcodeScanner: it answers after a read's time on the
// simulated clock, decodes only a label facing its window, and fails the reads the fault spoils.
#include <doctest/doctest.h>

#include <cmath>
#include <cstdio>
#include <string>

#include "devices/lab/sim_barcode_scanner.hpp"

using namespace labseq::lab;
using Read = labseq::robot::BarcodeScanner::Read;

namespace {

struct Bench {
  double clock = 100;
  ScannerView view = inView("BC123456");
  SimBarcodeScanner scanner{clock, [this] { return view; }};
  char code[32] = {};

  static ScannerView inView(const char* code) {
    ScannerView v;
    v.tube = v.labelled = true;
    std::snprintf(v.code, sizeof v.code, "%s", code);
    v.lateral = 0.001;
    v.height = 0.002;
    v.facing = 0.1;
    v.window = 0.02;
    return v;
  }

  // Triggers, then steps the clock in 10 ms control periods until the scanner answers.
  Read readOnce(double* took = nullptr) {
    scanner.trigger();
    const double start = clock;
    Read r;
    while ((r = scanner.poll(code, sizeof code)) == Read::Pending) clock += 0.01;
    if (took) *took = clock - start;
    return r;
  }
};

}  // namespace

TEST_CASE("a label facing the window is read after the read's time") {
  Bench b;
  double took = 0;
  CHECK(b.readOnce(&took) == Read::Code);
  CHECK(std::string(b.code) == "BC123456");
  CHECK(took == doctest::Approx(SimBarcodeScanner::kReadTime).epsilon(0.05));
  CHECK(b.scanner.poll(b.code, sizeof b.code) == Read::NoRead);  // one answer per trigger
}

TEST_CASE("no read: the label turned away, no label, the tube off the window, no tube") {
  Bench b;
  b.view.facing = 40 * M_PI / 180;
  CHECK(b.readOnce() == Read::NoRead);
  b.view.facing = -25 * M_PI / 180;
  CHECK(b.readOnce() == Read::Code);
  b.view.labelled = false;
  CHECK(b.readOnce() == Read::NoRead);
  b.view.labelled = true;
  b.view.lateral = 0.011;  // beyond half the 20 mm window
  CHECK(b.readOnce() == Read::NoRead);
  b.view.lateral = 0;
  b.view.height = -0.012;
  CHECK(b.readOnce() == Read::NoRead);
  b.view = ScannerView{};
  CHECK(b.readOnce() == Read::NoRead);
}

TEST_CASE("the window is looked at when the scanner answers, not when it was triggered") {
  Bench b;
  b.view.facing = M_PI;
  b.scanner.trigger();
  b.clock += 0.1;
  CHECK(b.scanner.poll(b.code, sizeof b.code) == Read::Pending);
  b.view.facing = 0;  // the arm finished turning the tube before the answer
  b.clock += 0.2;
  CHECK(b.scanner.poll(b.code, sizeof b.code) == Read::Code);
}

TEST_CASE("the fault spoils the first n reads, then the scanner reads again") {
  Bench b;
  b.scanner.failNextReads(2);
  CHECK(b.readOnce() == Read::NoRead);
  CHECK(b.scanner.lastSpoiled());
  CHECK(b.scanner.failuresLeft() == 1);
  CHECK(std::string(b.scanner.lastView().code) == "BC123456");
  CHECK(b.readOnce() == Read::NoRead);
  CHECK(b.readOnce() == Read::Code);
  CHECK_FALSE(b.scanner.lastSpoiled());
}

TEST_CASE("a code longer than the caller's buffer is cut, never overrun") {
  Bench b;
  b.view = Bench::inView(std::string(39, '7').c_str());
  char small[8];
  small[7] = 'x';
  b.scanner.trigger();
  b.clock += 1;
  CHECK(b.scanner.poll(small, sizeof small) == Read::Code);
  CHECK(std::string(small) == "7777777");
}
