#include "devices/lab/sim_barcode_scanner.hpp"

#include <cmath>

#include "devices/common/copy_text.hpp"

namespace labseq::lab {

namespace {
constexpr double kTimeSlack = 1e-6;  // s: a clock stepped in 10 ms increments reaches the due time
}

SimBarcodeScanner::SimBarcodeScanner(const double& clock, std::function<ScannerView()> view) : clock_(clock), view_(std::move(view)) {}

void SimBarcodeScanner::trigger() { due_ = clock_ + kReadTime; }

robot::BarcodeScanner::Read SimBarcodeScanner::poll(char* code, std::size_t size) {
  if (due_ < 0) return Read::NoRead;  // nothing triggered: nothing read
  if (clock_ + kTimeSlack < due_) return Read::Pending;
  due_ = -1;
  last_ = view_();
  const ScannerView& v = last_;
  const bool readable = v.tube && v.labelled && v.lateral <= v.window / 2 && std::abs(v.height) <= v.window / 2 &&
                        std::abs(v.facing) <= kMaxFacing;
  spoiled_ = failing_ > 0;  // the fault fails the first n reads, whatever the window shows
  if (spoiled_) --failing_;
  if (!readable || spoiled_) return Read::NoRead;
  copyText(v.code, code, size);
  return Read::Code;
}

void SimBarcodeScanner::healthDetail(char* buf, std::size_t size) const { copyText("the simulated scanner is well", buf, size); }

}  // namespace labseq::lab
