#pragma once
// The simulated barcode scanner: a robot::BarcodeScanner that answers from the simulated lab's
// truth (which tube is in the window, where its label faces), after the time a real read takes on
// the simulated clock. The robot side sees only the interface.
#include <functional>

#include "devices/robot/barcode_scanner.hpp"

namespace labseq::lab {

// What the window shows at a moment: the simulation's truth.
struct ScannerView {
  bool tube = false;      // a tube is held in front of the window
  bool labelled = false;  // it carries a label
  char code[40] = {};     // the label's code (fixed: the scanner's answer never allocates)
  double lateral = 0;     // m, the tube's axis from the window's centre line
  double height = 0;      // m, along the window
  double facing = 0;      // rad, the label from the window's normal
  double window = 0.02;   // m, the window's size
};

class SimBarcodeScanner final : public robot::BarcodeScanner {
 public:
  static constexpr double kReadTime = 0.25;  // s from trigger to answer
  static constexpr double kMaxFacing = 30 * 3.14159265358979323846 / 180;  // rad: the label decodes this far off the normal

  // clock: the simulated time (s), read at every call; view: what the window shows now.
  SimBarcodeScanner(const double& clock, std::function<ScannerView()> view);

  // The next n reads fail, as if the label were smeared (the dry run's fault BarcodeUnreadable).
  void failNextReads(int n) { failing_ = n; }
  int failuresLeft() const { return failing_; }
  // The answer to the last read as the lab saw it, for the dry run's events: the view and whether
  // the fault spoiled it.
  const ScannerView& lastView() const { return last_; }
  bool lastSpoiled() const { return spoiled_; }

  void trigger() override;
  Read poll(char* code, std::size_t size) override;
  void healthDetail(char* buf, std::size_t size) const override;

 private:
  const double& clock_;
  std::function<ScannerView()> view_;
  double due_ = -1;  // when the pending read answers; < 0: none pending
  int failing_ = 0;
  ScannerView last_;
  bool spoiled_ = false;
};

}  // namespace labseq::lab
