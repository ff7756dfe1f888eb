// An ATI Net F/T-class force/torque sensor over UDP (RDT, port 49152; ATI manual 9620-05-NET FT,
// the section "UDP Interface Using RDT"): a driver thread asks for high-speed streaming, checks
// every 36-byte record (size, sequence, status word, the calibration's rated range), scales the
// counts by counts-per-force/torque and keeps the newest wrench in a triple buffer; the control
// step's read() only copies it out. While the sensor is silent or unreachable the request is sent
// again every restartEvery seconds (a restarted Net F/T does not stream until asked).
#pragma once

#include <array>
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

#include "devices/arm/force_torque.hpp"
#include "devices/arm/triple_buffer.hpp"
#include "devices/common/result.hpp"

namespace labseq::arm {

// The RDT wire format, big-endian throughout.
namespace rdt {
constexpr uint16_t kHeader = 0x1234;
constexpr uint16_t kStopStreaming = 0x0000;
constexpr uint16_t kStartRealtime = 0x0002;  // high-speed real-time streaming
constexpr size_t kRequestSize = 8;           // uint16 header, uint16 command, uint32 sample count
constexpr size_t kRecordSize = 36;           // 3 x uint32 then 6 x int32

struct Record {
  uint32_t rdtSequence = 0;  // counts records sent since the stream started
  uint32_t ftSequence = 0;   // the sensor's own sample counter
  uint32_t status = 0;       // 0 = healthy; the manual's system status word otherwise
  std::array<int32_t, 6> counts{};  // Fx Fy Fz Tx Ty Tz
};

// sampleCount 0: stream until told to stop.
std::array<uint8_t, kRequestSize> request(uint16_t command, uint32_t sampleCount);
// False when `size` is not one record.
bool decode(const uint8_t* data, size_t size, Record& out);
void encode(const Record& record, uint8_t* out);  // kRecordSize bytes (responders, tests)
}  // namespace rdt

struct AtiNetFtOptions {
  std::string name = "wrist F/T";  // the robot configuration's name for it, in every message
  std::string host;                // the Net F/T's address (factory default 192.168.1.1)
  uint16_t port = 49152;           // RDT
  // The active calibration's counts per unit (the sensor's web page: "Counts per Force/Torque",
  // or cfgcpf/cfgcpt in netftapi2.xml), here per N and per Nm.
  double countsPerForce = 1000000;
  double countsPerTorque = 1000000;
  // The calibration's rated range (e.g. Mini45 SI-290-10: 290 N, 10 Nm): a reading beyond it is
  // treated as saturated, not delivered.
  double forceRange = 290;
  double torqueRange = 10;
  // Wrenches are delivered in the sensor's frame: set the tool transform on the sensor's own
  // configuration page (or mount it aligned) so that it is the TOOL frame the controller expects.
  double silentAfter = 0.05;   // s without a record: health Silent
  double restartEvery = 0.25;  // s between start requests while silent or unreachable
};

class AtiNetFt final : public ForceTorqueSensor {
 public:
  // Validates the options, opens the UDP socket (an address that does not resolve is refused
  // here) and starts the driver thread; it asks for the stream in the background.
  static Result<std::unique_ptr<AtiNetFt>> start(AtiNetFtOptions options);
  ~AtiNetFt() override;  // asks the sensor to stop streaming, stops the thread
  AtiNetFt(const AtiNetFt&) = delete;
  AtiNetFt& operator=(const AtiNetFt&) = delete;

  // From one thread only (the control step): the slot has one reader.
  bool read(Vector6& wrench) override;
  SensorHealth health() const override;
  // Why the health is what it is, naming the sensor and its address ("" while all is well).
  // Not for the control step: it takes a lock and copies a string.
  std::string why() const;
  // why(), into a fixed buffer: what the robot's error message quotes.
  void healthDetail(char* out, std::size_t size) const override;
  uint32_t lostRecords() const { return lost_.load(std::memory_order_relaxed); }

 private:
  explicit AtiNetFt(AtiNetFtOptions options);
  void run();
  bool openSocket();
  bool sendRequest(uint16_t command);
  bool onDatagram(const uint8_t* data, size_t size);
  void setHealth(SensorHealth health, const std::string& why);

  struct Sample {
    Vector6 wrench = Vector6::Zero();
    uint64_t serial = 0;  // 0: none yet
  };

  AtiNetFtOptions options_;
  std::string device_;  // "ATI Net F/T 'wrist F/T' at host:port"
  int fd_ = -1;
  int wake_ = -1;       // eventfd: the destructor wakes the thread
  std::atomic<bool> stop_{false};
  std::atomic<SensorHealth> health_{SensorHealth::Silent};
  std::atomic<uint32_t> lost_{0};
  mutable std::mutex whyMutex_;
  std::string why_;
  bool haveSequence_ = false;
  uint32_t lastSequence_ = 0;
  uint64_t published_ = 0;
  TripleBuffer<Sample> newest_;
  uint64_t taken_ = 0;  // control side: serial of the last sample read()
  std::thread thread_;
};

}  // namespace labseq::arm
