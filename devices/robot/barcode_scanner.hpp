#pragma once
// The barcode scanner's backend (docs/robot.md): the robot holds a tube in the scanner's window
// and triggers one read; the scanner answers later with the label's code, with "no read" (no
// label, or the label not facing the window: the robot turns the tube and triggers again), or
// with a fault. A hand-held class scanner on a serial line works this way (a trigger command, then
// the code or a no-read message); the simulated one answers from the simulated lab.
// The calls never allocate or block: the realtime loop polls them.
#include <cstddef>
#include <cstdint>

namespace labseq::robot {

class BarcodeScanner {
 public:
  enum class Read : uint8_t {
    Pending,  // no answer yet
    Code,     // the label was read: its code is in the caller's buffer
    NoRead,   // the scanner saw no code it could decode
    Fault,    // the scanner does not answer or answered nonsense: healthDetail says why
  };
  virtual ~BarcodeScanner() = default;
  // Starts one read; a trigger while one is pending restarts it.
  virtual void trigger() = 0;
  // The answer to the last trigger; Code copies the code, NUL-terminated, into code[0..size).
  virtual Read poll(char* code, std::size_t size) = 0;
  // Why the last answer was Fault, NUL-terminated into buf[0..size).
  virtual void healthDetail(char* buf, std::size_t size) const = 0;
};

}  // namespace labseq::robot
