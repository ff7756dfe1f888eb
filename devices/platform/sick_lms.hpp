// A SICK LMS1xx/LMS5xx-class laser scanner over TCP (CoLa A, port 2111): a driver thread logs in,
// asks for the scan stream (sEN LMDscandata 1), parses every sSN LMDscandata telegram and keeps
// the newest scan in a preallocated slot; the control step's takeScan() only copies it out.
// Loss of the connection is retried every reconnectEvery seconds (health Disconnected meanwhile).
#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

#include "devices/common/result.hpp"
#include "devices/platform/laser_scan.hpp"

namespace labseq::platform {

struct SickLmsOptions {
  std::string name = "laser";  // the robot configuration's name for it, in every message
  std::string host;            // address of the scanner (factory default 192.168.0.1)
  uint16_t port = 2111;        // CoLa A
  float rangeMax = 20;         // m (LMS1xx: 20; LMS5xx: 80); a beam beyond it reads 0
  double silentAfter = 0.25;   // s without a scan: health Silent
  double replyTimeout = 1.0;   // s for the answers to login and stream start
  double reconnectEvery = 0.5; // s between connection attempts
  std::string password = "F4724744";  // SetAccessMode level 03 ("authorized client") default
};

class SickLms final : public LaserScanner {
 public:
  // Validates the options and starts the driver thread; it connects in the background.
  static Result<std::unique_ptr<SickLms>> start(SickLmsOptions options);
  ~SickLms() override;  // asks the scanner to stop streaming, stops the thread
  SickLms(const SickLms&) = delete;
  SickLms& operator=(const SickLms&) = delete;

  // From one thread only (the control step): the slot has one reader.
  bool takeScan(LaserScan& out) override;
  ScannerHealth health() const override;
  // Why the health is what it is, naming the scanner and its address ("" while all is well).
  // Not for the control step: it takes a lock and copies a string.
  std::string why() const;
  // why(), into a fixed buffer: what the robot's error message quotes.
  void healthDetail(char* out, std::size_t size) const override;
  uint32_t badTelegrams() const { return badTelegrams_.load(std::memory_order_relaxed); }

 private:
  explicit SickLms(SickLmsOptions options);
  void run();
  bool connectOnce();
  bool handshake();
  void stream();
  bool sendTelegram(const char* body);
  // Reads until one whole telegram is framed into `body` or `deadline` (steady seconds) passes.
  enum class Read { Telegram, Timeout, Closed, Stopped };
  Read readTelegram(std::string& body, double deadline);
  void onTelegram(const std::string& body);
  void setHealth(ScannerHealth health, const std::string& why);
  double now() const;

  SickLmsOptions options_;
  std::string device_;  // "SICK LMS 'laser' at host:port"
  int fd_ = -1;
  int wake_ = -1;       // eventfd: the destructor wakes the thread
  std::atomic<bool> stop_{false};
  std::atomic<ScannerHealth> health_{ScannerHealth::Disconnected};
  std::atomic<uint32_t> badTelegrams_{0};
  mutable std::mutex whyMutex_;
  std::string why_;
  std::string inbox_;   // bytes received, not yet framed
  double lastScan_ = 0;

  // Newest-scan slot (a triple buffer): the driver thread parses into back_, publishes it through
  // middle_, takeScan() swaps it to front_. No lock, no allocation on either side.
  static constexpr uint8_t kIndex = 3, kFresh = 4;
  std::array<LaserScan, 3> slots_{};
  std::atomic<uint8_t> middle_{1};
  uint8_t back_ = 0;
  uint8_t front_ = 2;

  std::thread thread_;
};

}  // namespace labseq::platform
