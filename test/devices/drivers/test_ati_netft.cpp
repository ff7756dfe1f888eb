// The ATI Net F/T driver against an RDT responder in this process: a UDP socket that answers as
// ATI's Net F/T manual (9620-05-NET FT, section "UDP Interface Using RDT": the 8-byte RDT request
// with header 0x1234 and command 2 starts high-speed real-time streaming of 36-byte RDT records,
// rdt_sequence, ft_sequence, status, then Fx Fy Fz Tx Ty Tz as int32 counts, big-endian) describes.
#include <doctest/doctest.h>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <cmath>
#include <thread>

#include "devices/arm/ati_netft.hpp"
#include "test/devices/drivers/wait.hpp"

using namespace labseq;
using namespace labseq::arm;
using labseq::test::waitFor;

namespace {

class RdtResponder {
 public:
  explicit RdtResponder(uint16_t port = 0) {
    open(port);
    thread_ = std::thread([this] { run(); });
  }
  ~RdtResponder() {
    stop_ = true;
    thread_.join();
    if (fd_ >= 0) ::close(fd_);
  }
  uint16_t port() const { return port_; }

  std::atomic<bool> paused{false};       // streaming nothing (silence)
  std::atomic<bool> gone{false};         // the socket closed: the sensor is unreachable
  std::atomic<int> startRequests{0};
  std::atomic<int> stopRequests{0};
  std::atomic<uint32_t> status{0};       // the status word of the records sent
  std::atomic<int32_t> fx{1500000};      // counts
  std::atomic<int32_t> tz{-250000};
  std::atomic<int> shortDatagrams{0};    // how many 20-byte datagrams to send, then pause
  std::atomic<int> skip{0};              // rdt_sequence numbers to skip (lost datagrams)

 private:
  void open(uint16_t port) {
    fd_ = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC | SOCK_NONBLOCK, 0);
    sockaddr_in addr{};
    addr.sin_family = AF_INET;
    addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    addr.sin_port = htons(port);
    REQUIRE(::bind(fd_, reinterpret_cast<sockaddr*>(&addr), sizeof addr) == 0);
    socklen_t len = sizeof addr;
    ::getsockname(fd_, reinterpret_cast<sockaddr*>(&addr), &len);
    port_ = ntohs(addr.sin_port);
  }

  void run() {
    sockaddr_in client{};
    bool streaming = false;
    uint32_t sequence = 0;
    auto next = std::chrono::steady_clock::now();
    while (!stop_) {
      if (gone && fd_ >= 0) {
        ::close(fd_);
        fd_ = -1;
        streaming = false;
      }
      if (!gone && fd_ < 0) open(port_);  // back on the same port
      if (fd_ < 0) {
        test::sleepSeconds(0.002);
        continue;
      }
      pollfd p{fd_, POLLIN, 0};
      ::poll(&p, 1, 1);
      uint8_t request[64];
      socklen_t len = sizeof client;
      const ssize_t n = ::recvfrom(fd_, request, sizeof request, 0, reinterpret_cast<sockaddr*>(&client), &len);
      if (n == static_cast<ssize_t>(rdt::kRequestSize) && request[0] == 0x12 && request[1] == 0x34) {
        const int command = request[2] << 8 | request[3];
        if (command == rdt::kStartRealtime) {
          ++startRequests;
          streaming = true;
          sequence = 0;
        } else if (command == rdt::kStopStreaming) {
          ++stopRequests;
          streaming = false;
        }
      }
      const auto now = std::chrono::steady_clock::now();
      if (!streaming || paused || now < next) continue;
      next = now + std::chrono::milliseconds(1);  // 1 kHz
      uint8_t out[rdt::kRecordSize];
      if (shortDatagrams > 0) {
        if (--shortDatagrams == 0) paused = true;  // hold still, so that the test sees the state it left
        ::sendto(fd_, out, 20, 0, reinterpret_cast<sockaddr*>(&client), sizeof client);
        continue;
      }
      sequence += 1 + static_cast<uint32_t>(skip.exchange(0));
      rdt::Record r;
      r.rdtSequence = sequence;
      r.ftSequence = sequence * 7;
      r.status = status;
      r.counts = {fx.load(), -2000000, 9810000, 100000, 0, tz.load()};
      rdt::encode(r, out);
      ::sendto(fd_, out, sizeof out, 0, reinterpret_cast<sockaddr*>(&client), sizeof client);
    }
  }

  int fd_ = -1;
  uint16_t port_ = 0;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

AtiNetFtOptions optionsFor(uint16_t port) {
  AtiNetFtOptions o;
  o.name = "wrist";
  o.host = "127.0.0.1";
  o.port = port;
  o.silentAfter = 0.05;
  o.restartEvery = 0.05;
  return o;
}

std::string deviceName(uint16_t port) { return "ATI Net F/T 'wrist' at 127.0.0.1:" + std::to_string(port); }

// Drains what is there, then waits for one fresh sample.
bool freshSample(AtiNetFt& ft, Vector6& w) {
  while (ft.read(w)) {
  }
  return waitFor([&] { return ft.read(w); });
}

}  // namespace

TEST_CASE("RDT: the request and the record are the manual's big-endian layouts") {
  const auto request = rdt::request(rdt::kStartRealtime, 0);
  CHECK(request == std::array<uint8_t, 8>{0x12, 0x34, 0x00, 0x02, 0, 0, 0, 0});
  const auto hundred = rdt::request(rdt::kStartRealtime, 100);
  CHECK(hundred[7] == 100);

  rdt::Record r;
  r.rdtSequence = 0x01020304;
  r.ftSequence = 5;
  r.status = 0x80000000;
  r.counts = {-1, 2, -3, 4, -5, 6};
  uint8_t bytes[rdt::kRecordSize];
  rdt::encode(r, bytes);
  CHECK(bytes[0] == 0x01);
  CHECK(bytes[3] == 0x04);
  CHECK(bytes[8] == 0x80);
  CHECK(bytes[12] == 0xFF);  // Fx = -1
  rdt::Record back;
  REQUIRE(rdt::decode(bytes, sizeof bytes, back));
  CHECK(back.rdtSequence == r.rdtSequence);
  CHECK(back.counts == r.counts);
  CHECK_FALSE(rdt::decode(bytes, 35, back));
}

TEST_CASE("ATI Net F/T driver: streams, scales counts by counts per force and torque") {
  RdtResponder sensor;
  auto ft = AtiNetFt::start(optionsFor(sensor.port()));
  REQUIRE(ft.ok());
  Vector6 w;
  REQUIRE(waitFor([&] { return (*ft)->read(w); }));
  CHECK((*ft)->health() == SensorHealth::Ok);
  CHECK((*ft)->why().empty());
  CHECK(w[0] == doctest::Approx(1.5));
  CHECK(w[1] == doctest::Approx(-2.0));
  CHECK(w[2] == doctest::Approx(9.81));
  CHECK(w[3] == doctest::Approx(0.1));
  CHECK(w[5] == doctest::Approx(-0.25));
  CHECK(sensor.startRequests >= 1);

  sensor.skip = 3;
  REQUIRE(waitFor([&] { return (*ft)->lostRecords() == 3; }));

  sensor.paused = true;
  test::sleepSeconds(0.01);
  while ((*ft)->read(w)) {
  }
  CHECK_FALSE((*ft)->read(w));  // nothing new since the last read
}

TEST_CASE("ATI Net F/T driver: a datagram that is not one record is BadFrame") {
  RdtResponder sensor;
  AtiNetFtOptions o = optionsFor(sensor.port());
  o.silentAfter = 1.0;  // the pause after the bad datagram is not silence here
  auto ft = AtiNetFt::start(o);
  REQUIRE(ft.ok());
  Vector6 w;
  REQUIRE(waitFor([&] { return (*ft)->read(w); }));
  sensor.paused = true;
  test::sleepSeconds(0.01);
  while ((*ft)->read(w)) {
  }
  sensor.shortDatagrams = 1;
  sensor.paused = false;
  REQUIRE(waitFor([&] { return (*ft)->health() == SensorHealth::BadFrame; }));
  CHECK((*ft)->why() == deviceName(sensor.port()) + ": a datagram of 20 bytes; RDT records are 36 (record dropped)");
  {
    char detail[256];  // what the arm controller quotes, through the sensor interface
    static_cast<const labseq::arm::ForceTorqueSensor&>(**ft).healthDetail(detail, sizeof detail);
    CHECK(std::string(detail) == (*ft)->why());
    char tiny[8];  // truncated, still terminated
    (*ft)->healthDetail(tiny, sizeof tiny);
    CHECK(std::string(tiny) == (*ft)->why().substr(0, 7));
  }
  CHECK_FALSE((*ft)->read(w));
  sensor.paused = false;
  REQUIRE(waitFor([&] { return (*ft)->health() == SensorHealth::Ok; }));  // the next record is good
  CHECK((*ft)->read(w));
}

TEST_CASE("ATI Net F/T driver: an error status word and counts beyond the rated range are Saturated, not delivered") {
  RdtResponder sensor;
  auto ft = AtiNetFt::start(optionsFor(sensor.port()));
  REQUIRE(ft.ok());
  Vector6 w;
  REQUIRE(waitFor([&] { return (*ft)->read(w); }));

  sensor.status = 0x80010000;
  REQUIRE(waitFor([&] { return (*ft)->health() == SensorHealth::Saturated; }));
  CHECK((*ft)->why().find("status word 0x80010000") != std::string::npos);
  while ((*ft)->read(w)) {
  }
  test::sleepSeconds(0.02);
  CHECK_FALSE((*ft)->read(w));  // the stream goes on, but nothing is delivered
  CHECK((*ft)->health() == SensorHealth::Saturated);  // records arrive: not Silent

  sensor.status = 0;
  REQUIRE(freshSample(**ft, w));
  CHECK((*ft)->health() == SensorHealth::Ok);

  sensor.fx = 400000000;  // 400 N on a 290 N calibration
  REQUIRE(waitFor([&] { return (*ft)->health() == SensorHealth::Saturated; }));
  CHECK((*ft)->why().find("400.0 N") != std::string::npos);
  sensor.fx = INT32_MIN;  // the most negative count: beyond range too
  test::sleepSeconds(0.02);
  while ((*ft)->read(w)) {
  }
  test::sleepSeconds(0.02);
  CHECK_FALSE((*ft)->read(w));
  CHECK((*ft)->health() == SensorHealth::Saturated);
}

TEST_CASE("ATI Net F/T driver: silence is Silent and the driver asks again until the stream is back") {
  RdtResponder sensor;
  auto ft = AtiNetFt::start(optionsFor(sensor.port()));
  REQUIRE(ft.ok());
  Vector6 w;
  REQUIRE(waitFor([&] { return (*ft)->read(w); }));
  const int asked = sensor.startRequests;
  sensor.paused = true;
  REQUIRE(waitFor([&] { return (*ft)->health() == SensorHealth::Silent; }));
  CHECK((*ft)->why().find(deviceName(sensor.port()) + ": no RDT record for") == 0);
  REQUIRE(waitFor([&] { return sensor.startRequests > asked + 1; }));
  sensor.paused = false;
  REQUIRE(freshSample(**ft, w));
  CHECK((*ft)->health() == SensorHealth::Ok);
}

TEST_CASE("ATI Net F/T driver: a sensor that is gone is Disconnected, and streams again when it is back") {
  RdtResponder sensor;
  auto ft = AtiNetFt::start(optionsFor(sensor.port()));
  REQUIRE(ft.ok());
  Vector6 w;
  REQUIRE(waitFor([&] { return (*ft)->read(w); }));
  sensor.gone = true;
  REQUIRE(waitFor([&] { return (*ft)->health() == SensorHealth::Disconnected; }));
  CHECK((*ft)->why().find("unreachable") != std::string::npos);
  sensor.gone = false;
  REQUIRE(freshSample(**ft, w));
  CHECK((*ft)->health() == SensorHealth::Ok);
  CHECK(w[2] == doctest::Approx(9.81));
}

TEST_CASE("ATI Net F/T driver: bad calibration values are refused up front") {
  AtiNetFtOptions o = optionsFor(49152);
  o.countsPerForce = std::nan("");
  auto r = AtiNetFt::start(o);
  REQUIRE_FALSE(r.ok());
  CHECK(r.error().code == ErrorCode::Invalid);
  CHECK(r.error().message.find("ATI Net F/T 'wrist': counts per force/torque must be positive") == 0);
  o = optionsFor(49152);
  o.torqueRange = 0;
  CHECK_FALSE(AtiNetFt::start(o).ok());
}

TEST_CASE("ATI Net F/T driver: stops the stream when it goes") {
  RdtResponder sensor;
  {
    auto ft = AtiNetFt::start(optionsFor(sensor.port()));
    REQUIRE(ft.ok());
    Vector6 w;
    REQUIRE(waitFor([&] { return (*ft)->read(w); }));
  }
  CHECK(waitFor([&] { return sensor.stopRequests == 1; }));
}
