// The SICK LMS1xx/LMS5xx driver against a CoLa A responder in this process: a TCP server thread
// that answers as the SICK "Telegram Listing" LMS1xx/LMS5xx describes (SetAccessMode -> sAN
// SetAccessMode 1, sEN LMDscandata 1 -> sEA LMDscandata 1, then one sSN LMDscandata telegram per
// scan; field layout from the listing's LMDscandata section, see lms_telegrams.hpp).
#include <doctest/doctest.h>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <cmath>
#include <mutex>
#include <numbers>
#include <string>
#include <thread>
#include <vector>

#include "devices/platform/sick_lms.hpp"
#include "devices/platform/sick_lms_telegram.hpp"
#include "test/devices/drivers/lms_telegrams.hpp"
#include "test/devices/drivers/wait.hpp"

using namespace labseq;
using namespace labseq::platform;
using labseq::test::waitFor;

namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

class ColaResponder {
 public:
  ColaResponder() {
    listen_ = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
    const int one = 1;
    ::setsockopt(listen_, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
    sockaddr_in addr{};
    addr.sin_family = AF_INET;
    addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    REQUIRE(::bind(listen_, reinterpret_cast<sockaddr*>(&addr), sizeof addr) == 0);
    REQUIRE(::listen(listen_, 4) == 0);
    socklen_t len = sizeof addr;
    ::getsockname(listen_, reinterpret_cast<sockaddr*>(&addr), &len);
    port_ = ntohs(addr.sin_port);
    thread_ = std::thread([this] { run(); });
  }
  ~ColaResponder() {
    stop_ = true;
    thread_.join();
    if (client_ >= 0) ::close(client_);
    ::close(listen_);
  }
  uint16_t port() const { return port_; }

  std::atomic<bool> acceptLogin{true};
  std::atomic<bool> paused{false};   // connected, streaming nothing (silence)
  std::atomic<bool> dropClient{false};
  std::atomic<int> connections{0};
  std::atomic<uint32_t> counter{1};  // the next scan's counter

  void sendRaw(const std::string& bytes) {
    std::lock_guard lock(mutex_);
    raw_.push_back(bytes);
  }
  std::vector<std::string> requests() {
    std::lock_guard lock(mutex_);
    return requests_;
  }

 private:
  void send(const std::string& bytes) {
    if (client_ >= 0) (void)!::send(client_, bytes.data(), bytes.size(), MSG_NOSIGNAL);
  }

  void run() {
    std::string inbox;
    auto nextScan = std::chrono::steady_clock::now();
    while (!stop_) {
      pollfd fds[2] = {{listen_, POLLIN, 0}, {client_, POLLIN, 0}};
      ::poll(fds, client_ >= 0 ? 2 : 1, 2);
      if (fds[0].revents & POLLIN) {
        const int fd = ::accept4(listen_, nullptr, nullptr, SOCK_CLOEXEC);
        if (client_ >= 0) ::close(client_);
        client_ = fd;
        streaming_ = false;
        inbox.clear();
        ++connections;
      }
      if (client_ >= 0 && (fds[1].revents & POLLIN)) {
        char chunk[4096];
        const ssize_t n = ::recv(client_, chunk, sizeof chunk, 0);
        if (n <= 0) {
          ::close(client_);
          client_ = -1;
          continue;
        }
        inbox.append(chunk, static_cast<size_t>(n));
        size_t etx;
        while ((etx = inbox.find('\x03')) != std::string::npos) {
          const std::string body = inbox.substr(1, etx - 1);
          inbox.erase(0, etx + 1);
          answer(body);
        }
      }
      if (dropClient.exchange(false) && client_ >= 0) {
        ::close(client_);
        client_ = -1;
      }
      {
        std::lock_guard lock(mutex_);
        for (const auto& bytes : raw_) send(bytes);
        raw_.clear();
      }
      const auto now = std::chrono::steady_clock::now();
      if (streaming_ && !paused && now >= nextScan) {
        send(test::frame(test::scanBody(test::lms1xxScan(counter++))));
        nextScan = now + std::chrono::milliseconds(20);  // 50 Hz, the LMS1xx's rate
      }
    }
  }

  void answer(const std::string& body) {
    {
      std::lock_guard lock(mutex_);
      requests_.push_back(body);
    }
    if (body.starts_with("sMN SetAccessMode 03 ")) {
      send(test::frame(acceptLogin && body == "sMN SetAccessMode 03 F4724744" ? "sAN SetAccessMode 1" : "sAN SetAccessMode 0"));
    } else if (body == "sEN LMDscandata 1") {
      send(test::frame("sEA LMDscandata 1"));
      streaming_ = true;
    } else if (body == "sEN LMDscandata 0") {
      send(test::frame("sEA LMDscandata 0"));
      streaming_ = false;
    } else {
      send(test::frame("sFA 2"));  // Sopas_Error_METHODIN_UNKNOWNINDEX
    }
  }

  int listen_ = -1, client_ = -1;
  uint16_t port_ = 0;
  bool streaming_ = false;
  std::atomic<bool> stop_{false};
  std::mutex mutex_;
  std::vector<std::string> raw_, requests_;
  std::thread thread_;
};

SickLmsOptions optionsFor(uint16_t port) {
  SickLmsOptions o;
  o.name = "front";
  o.host = "127.0.0.1";
  o.port = port;
  o.silentAfter = 0.15;
  o.replyTimeout = 0.5;
  o.reconnectEvery = 0.05;
  return o;
}

std::string deviceName(uint16_t port) { return "SICK LMS 'front' at 127.0.0.1:" + std::to_string(port); }

}  // namespace

TEST_CASE("LMDscandata: a 541-beam LMS1xx scan with an 8-bit RSSI1 channel") {
  LaserScan scan;
  cola::ScanHeader header;
  const auto err = cola::parseScanData(test::scanBody(test::lms1xxScan(0x2A)), 20.0f, scan, header);
  REQUIRE_FALSE(err);
  CHECK(scan.count == 541);
  CHECK(scan.sequence == 0x2A);
  CHECK(header.scanCounter == 0x2A);
  CHECK(header.telegramCounter == 0x2A + 7);
  CHECK(header.serial == 0x89A61D);
  CHECK(header.deviceStatus == 0);
  CHECK(header.scanFrequency == doctest::Approx(50.0));
  // SICK's -45 deg is the robot's -135 deg (SICK's 90 deg points straight ahead).
  CHECK(scan.angleMin == doctest::Approx(-135 * kDeg).epsilon(1e-6));
  CHECK(scan.angleIncrement == doctest::Approx(0.5 * kDeg).epsilon(1e-6));
  CHECK(scan.ranges[0] == doctest::Approx(1.0));
  CHECK(scan.ranges[540] == doctest::Approx(1.540));
  CHECK(scan.intensities[300] == doctest::Approx(300 % 256));
  CHECK(scan.rangeMax == 20.0f);
}

TEST_CASE("LMDscandata: RSSI1 as a 16-bit channel, scale factor 2, no echo and beyond range") {
  test::ScanSpec s;
  s.rssi8Bit = false;
  s.scale = "40000000";  // 2.0
  s.startAngle = -50000;  // LMS5xx: -5 deg
  s.step = 1667;
  s.ranges = {0, 500, 15000};  // no echo, 1 m, 30 m (beyond 20 m)
  s.rssi = {7, 8, 9};
  LaserScan scan;
  cola::ScanHeader header;
  REQUIRE_FALSE(cola::parseScanData(test::scanBody(s), 20.0f, scan, header));
  CHECK(scan.count == 3);
  CHECK(scan.ranges[0] == 0.0f);
  CHECK(scan.ranges[1] == doctest::Approx(1.0));
  CHECK(scan.ranges[2] == 0.0f);
  CHECK(scan.intensities[2] == doctest::Approx(18.0));
  CHECK(scan.angleMin == doctest::Approx(-95 * kDeg).epsilon(1e-6));
}

TEST_CASE("LMDscandata: bad telegrams name the field and why") {
  LaserScan scan;
  cola::ScanHeader header;
  const std::string good = test::scanBody(test::lms1xxScan(1));

  auto e = cola::parseScanData(good.substr(0, good.size() / 2), 20.0f, scan, header);
  REQUIRE(e);
  CHECK_FALSE(e.outOfRange);
  CHECK(std::string(e.why) == "the telegram ends early");

  std::string nonHex = good;
  nonHex.replace(nonHex.find(" 89A61D "), 8, " 89X61D ");
  e = cola::parseScanData(nonHex, 20.0f, scan, header);
  REQUIRE(e);
  CHECK(std::string(e.field) == "serial number");

  e = cola::parseScanData("sSN LMDscandatax 1", 20.0f, scan, header);
  REQUIRE(e);
  CHECK(std::string(e.field) == "command");

  test::ScanSpec noRssi = test::lms1xxScan(1);
  noRssi.rssi.clear();
  e = cola::parseScanData(test::scanBody(noRssi), 20.0f, scan, header);
  REQUIRE(e);
  CHECK(std::string(e.field) == "RSSI1");
  CHECK(std::string(e.why).find("remission") != std::string::npos);

  test::ScanSpec mismatch = test::lms1xxScan(1);
  mismatch.rssi.pop_back();
  e = cola::parseScanData(test::scanBody(mismatch), 20.0f, scan, header);
  REQUIRE(e);
  CHECK(std::string(e.field) == "RSSI1");
}

TEST_CASE("LMDscandata: out-of-range values are refused as such") {
  LaserScan scan;
  cola::ScanHeader header;
  test::ScanSpec nan = test::lms1xxScan(1);
  nan.scale = "7FC00000";  // NaN
  auto e = cola::parseScanData(test::scanBody(nan), 20.0f, scan, header);
  REQUIRE(e);
  CHECK(e.outOfRange);
  CHECK(std::string(e.field) == "scale factor");

  test::ScanSpec many;
  many.ranges.assign(LaserScan::kMaxBeams + 1, 1000);
  many.rssi.assign(LaserScan::kMaxBeams + 1, 1);
  many.step = 1000;
  e = cola::parseScanData(test::scanBody(many), 20.0f, scan, header);
  REQUIRE(e);
  CHECK(e.outOfRange);
  CHECK(std::string(e.field) == "number of data");

  test::ScanSpec zeroStep = test::lms1xxScan(1);
  zeroStep.step = 0;
  e = cola::parseScanData(test::scanBody(zeroStep), 20.0f, scan, header);
  REQUIRE(e);
  CHECK(std::string(e.field) == "angular step");
}

TEST_CASE("SICK LMS driver: logs in, streams, and hands out the newest scan") {
  ColaResponder lms;
  auto driver = SickLms::start(optionsFor(lms.port()));
  REQUIRE(driver.ok());
  LaserScan scan;
  REQUIRE(waitFor([&] { return (*driver)->takeScan(scan); }));
  CHECK((*driver)->health() == ScannerHealth::Ok);
  CHECK((*driver)->why().empty());
  CHECK(scan.count == 541);
  CHECK(scan.ranges[10] == doctest::Approx(1.010));
  CHECK(scan.stamp > 0);
  const uint32_t first = scan.sequence;
  REQUIRE(waitFor([&] { return (*driver)->takeScan(scan); }));
  CHECK(scan.sequence > first);
  const auto requests = lms.requests();
  REQUIRE(requests.size() >= 2);
  CHECK(requests[0] == "sMN SetAccessMode 03 F4724744");
  CHECK(requests[1] == "sEN LMDscandata 1");

  // Nothing new: takeScan says so instead of handing out the same scan again.
  lms.paused = true;
  test::sleepSeconds(0.05);
  while ((*driver)->takeScan(scan)) {
  }
  CHECK_FALSE((*driver)->takeScan(scan));
}

TEST_CASE("SICK LMS driver: a bad telegram is dropped with BadFrame, good ones bring it back") {
  ColaResponder lms;
  SickLmsOptions o = optionsFor(lms.port());
  o.silentAfter = 2.0;  // the pause around the injected telegram is not silence here
  auto driver = SickLms::start(o);
  REQUIRE(driver.ok());
  LaserScan scan;
  REQUIRE(waitFor([&] { return (*driver)->takeScan(scan); }));
  lms.paused = true;
  test::sleepSeconds(0.03);
  while ((*driver)->takeScan(scan)) {
  }
  const uint32_t before = scan.sequence;
  std::string bad = test::scanBody(test::lms1xxScan(lms.counter++));
  bad.replace(bad.find(" DIST1 "), 7, " DIST1 3F8G0000 ");  // a scale factor that is not hex
  lms.sendRaw(test::frame(bad));
  REQUIRE(waitFor([&] { return (*driver)->health() == ScannerHealth::BadFrame; }));
  CHECK((*driver)->why().find(deviceName(lms.port())) == 0);
  CHECK((*driver)->why().find("LMDscandata field") != std::string::npos);
  {
    char detail[512];  // what the platform quotes, through the scanner interface
    static_cast<const labseq::platform::LaserScanner&>(**driver).healthDetail(detail, sizeof detail);
    CHECK(std::string(detail) == (*driver)->why().substr(0, sizeof detail - 1));
  }
  CHECK_FALSE((*driver)->takeScan(scan));
  CHECK((*driver)->badTelegrams() == 1);

  // Bytes outside the framing are bad frames too.
  lms.sendRaw("garbage");
  REQUIRE(waitFor([&] { return (*driver)->why().find("outside STX..ETX") != std::string::npos; }));
  CHECK((*driver)->health() == ScannerHealth::BadFrame);

  lms.paused = false;
  REQUIRE(waitFor([&] { return (*driver)->takeScan(scan); }));
  CHECK((*driver)->health() == ScannerHealth::Ok);
  CHECK(scan.sequence >= before + 2);  // the dropped scan shows as a gap in the counter
}

TEST_CASE("SICK LMS driver: out-of-range scans and an error device status are refused") {
  ColaResponder lms;
  SickLmsOptions o = optionsFor(lms.port());
  o.silentAfter = 2.0;  // the pause around the injected telegram is not silence here
  auto driver = SickLms::start(o);
  REQUIRE(driver.ok());
  LaserScan scan;
  REQUIRE(waitFor([&] { return (*driver)->takeScan(scan); }));
  lms.paused = true;
  test::sleepSeconds(0.03);
  while ((*driver)->takeScan(scan)) {
  }
  test::ScanSpec nan = test::lms1xxScan(lms.counter++);
  nan.scale = "7FC00000";
  lms.sendRaw(test::frame(test::scanBody(nan)));
  REQUIRE(waitFor([&] { return (*driver)->health() == ScannerHealth::OutOfRange; }));
  CHECK((*driver)->why().find("'scale factor'") != std::string::npos);
  CHECK_FALSE((*driver)->takeScan(scan));

  test::ScanSpec error = test::lms1xxScan(lms.counter++);
  error.deviceStatus = 1;
  lms.sendRaw(test::frame(test::scanBody(error)));
  REQUIRE(waitFor([&] { return (*driver)->why().find("device status 1 (error)") != std::string::npos; }));
  CHECK((*driver)->health() == ScannerHealth::OutOfRange);
  CHECK_FALSE((*driver)->takeScan(scan));
}

TEST_CASE("SICK LMS driver: silence is Silent, the stream's return is Ok") {
  ColaResponder lms;
  auto driver = SickLms::start(optionsFor(lms.port()));
  REQUIRE(driver.ok());
  LaserScan scan;
  REQUIRE(waitFor([&] { return (*driver)->takeScan(scan); }));
  lms.paused = true;
  REQUIRE(waitFor([&] { return (*driver)->health() == ScannerHealth::Silent; }));
  CHECK((*driver)->why().find(deviceName(lms.port()) + ": no scan for") == 0);
  lms.paused = false;
  REQUIRE(waitFor([&] { return (*driver)->health() == ScannerHealth::Ok; }));
  CHECK(lms.connections == 1);  // silence alone does not reconnect
}

TEST_CASE("SICK LMS driver: a dropped connection is Disconnected, then reconnected") {
  ColaResponder lms;
  SickLmsOptions o = optionsFor(lms.port());
  o.reconnectEvery = 0.3;  // long enough to see Disconnected before the reconnection
  auto driver = SickLms::start(o);
  REQUIRE(driver.ok());
  LaserScan scan;
  REQUIRE(waitFor([&] { return (*driver)->takeScan(scan); }));
  lms.dropClient = true;
  REQUIRE(waitFor([&] { return (*driver)->health() == ScannerHealth::Disconnected; }));
  CHECK((*driver)->why().find("connection lost") != std::string::npos);
  REQUIRE(waitFor([&] { return lms.connections == 2 && (*driver)->health() == ScannerHealth::Ok; }));
  while ((*driver)->takeScan(scan)) {
  }
  REQUIRE(waitFor([&] { return (*driver)->takeScan(scan); }));
  CHECK(scan.count == 541);
}

TEST_CASE("SICK LMS driver: a refused login and a missing scanner are Disconnected with the reason") {
  ColaResponder lms;
  lms.acceptLogin = false;
  auto driver = SickLms::start(optionsFor(lms.port()));
  REQUIRE(driver.ok());
  REQUIRE(waitFor([&] { return (*driver)->why().find("answered 'sAN SetAccessMode 0'") != std::string::npos; }));
  CHECK((*driver)->health() == ScannerHealth::Disconnected);
  LaserScan scan;
  CHECK_FALSE((*driver)->takeScan(scan));

  // A port where nothing listens: the listener of a responder that is gone.
  uint16_t deadPort;
  {
    ColaResponder gone;
    deadPort = gone.port();
  }
  auto missing = SickLms::start(optionsFor(deadPort));
  REQUIRE(missing.ok());
  REQUIRE(waitFor([&] { return (*missing)->why().find("cannot connect") != std::string::npos; }));
  CHECK((*missing)->health() == ScannerHealth::Disconnected);
  CHECK((*missing)->why().find(deviceName(deadPort)) == 0);
}

TEST_CASE("SICK LMS driver: bad options are refused up front") {
  SickLmsOptions o = optionsFor(2111);
  o.host.clear();
  auto r = SickLms::start(o);
  REQUIRE_FALSE(r.ok());
  CHECK(r.error().code == ErrorCode::Invalid);
  CHECK(r.error().message == "SICK LMS 'front': no host address");
  o = optionsFor(2111);
  o.rangeMax = std::nanf("");
  r = SickLms::start(o);
  REQUIRE_FALSE(r.ok());
  CHECK(r.error().message.find("range max") != std::string::npos);
}
