#include "devices/platform/sick_lms.hpp"

#include <netdb.h>
#include <poll.h>
#include <sys/eventfd.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstring>
#include <fcntl.h>

#include "devices/platform/sick_lms_telegram.hpp"
#include "devices/common/copy_text.hpp"

namespace labseq::platform {

namespace {

constexpr size_t kMaxTelegram = 64 * 1024;  // a 1141-beam DIST1+RSSI1 scan is about 12 KiB

std::string errnoText(int err) { return std::strerror(err); }

}  // namespace

Result<std::unique_ptr<SickLms>> SickLms::start(SickLmsOptions options) {
  const std::string who = "SICK LMS '" + options.name + "'";
  if (options.host.empty()) return Error{ErrorCode::Invalid, who + ": no host address"};
  if (options.port == 0) return Error{ErrorCode::Invalid, who + ": port 0"};
  if (!(options.rangeMax > 0) || !std::isfinite(options.rangeMax))
    return Error{ErrorCode::Invalid, who + ": range max must be a positive number of metres"};
  for (double s : {options.silentAfter, options.replyTimeout, options.reconnectEvery})
    if (!(s > 0) || !std::isfinite(s)) return Error{ErrorCode::Invalid, who + ": timeouts must be positive seconds"};
  if (options.password.size() != 8) return Error{ErrorCode::Invalid, who + ": the password is an 8-digit hex hash"};
  std::unique_ptr<SickLms> lms(new SickLms(std::move(options)));
  lms->wake_ = ::eventfd(0, EFD_CLOEXEC | EFD_NONBLOCK);
  if (lms->wake_ < 0) return Error{ErrorCode::Io, lms->device_ + ": eventfd: " + errnoText(errno)};
  lms->thread_ = std::thread([p = lms.get()] { p->run(); });
  return lms;
}

SickLms::SickLms(SickLmsOptions options) : options_(std::move(options)) {
  device_ = "SICK LMS '" + options_.name + "' at " + options_.host + ":" + std::to_string(options_.port);
  why_ = device_ + ": not connected yet";
  inbox_.reserve(2 * kMaxTelegram);
}

SickLms::~SickLms() {
  stop_.store(true);
  if (wake_ >= 0) {
    const uint64_t one = 1;
    (void)!::write(wake_, &one, sizeof one);
  }
  if (thread_.joinable()) thread_.join();
  if (wake_ >= 0) ::close(wake_);
}

double SickLms::now() const {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

bool SickLms::takeScan(LaserScan& out) {
  if (!(middle_.load(std::memory_order_acquire) & kFresh)) return false;
  front_ = middle_.exchange(front_, std::memory_order_acq_rel) & kIndex;
  out = slots_[front_];
  return true;
}

ScannerHealth SickLms::health() const { return health_.load(std::memory_order_acquire); }

std::string SickLms::why() const {
  std::lock_guard lock(whyMutex_);
  return why_;
}

void SickLms::healthDetail(char* out, std::size_t size) const {
  std::lock_guard lock(whyMutex_);
  copyText(why_, out, size);
}

void SickLms::setHealth(ScannerHealth health, const std::string& why) {
  {
    std::lock_guard lock(whyMutex_);
    why_ = why;
  }
  health_.store(health, std::memory_order_release);
}

void SickLms::run() {
  while (!stop_.load()) {
    if (connectOnce() && handshake()) stream();
    if (fd_ >= 0) {
      if (!stop_.load()) ::close(fd_);
      else {
        (void)sendTelegram("sEN LMDscandata 0");  // leave the scanner quiet
        ::close(fd_);
      }
      fd_ = -1;
    }
    if (stop_.load()) break;
    pollfd wake{wake_, POLLIN, 0};
    ::poll(&wake, 1, static_cast<int>(options_.reconnectEvery * 1000));
  }
}

bool SickLms::connectOnce() {
  addrinfo hints{};
  hints.ai_family = AF_UNSPEC;
  hints.ai_socktype = SOCK_STREAM;
  addrinfo* found = nullptr;
  const std::string port = std::to_string(options_.port);
  if (int rc = ::getaddrinfo(options_.host.c_str(), port.c_str(), &hints, &found); rc != 0) {
    setHealth(ScannerHealth::Disconnected, device_ + ": cannot resolve the host: " + ::gai_strerror(rc));
    return false;
  }
  std::string failure = "no address";
  for (addrinfo* a = found; a && fd_ < 0; a = a->ai_next) {
    const int fd = ::socket(a->ai_family, a->ai_socktype | SOCK_NONBLOCK | SOCK_CLOEXEC, a->ai_protocol);
    if (fd < 0) {
      failure = errnoText(errno);
      continue;
    }
    int rc = ::connect(fd, a->ai_addr, a->ai_addrlen);
    if (rc < 0 && errno == EINPROGRESS) {
      pollfd fds[2] = {{fd, POLLOUT, 0}, {wake_, POLLIN, 0}};
      rc = ::poll(fds, 2, static_cast<int>(options_.replyTimeout * 1000));
      int err = 0;
      socklen_t len = sizeof err;
      if (rc == 0) err = ETIMEDOUT;
      else if (rc < 0) err = errno;
      else if (fds[1].revents) err = ECANCELED;
      else ::getsockopt(fd, SOL_SOCKET, SO_ERROR, &err, &len);
      rc = err ? -1 : 0;
      errno = err;
    }
    if (rc < 0) {
      failure = errnoText(errno);
      ::close(fd);
      continue;
    }
    fd_ = fd;
  }
  ::freeaddrinfo(found);
  if (fd_ < 0) setHealth(ScannerHealth::Disconnected, device_ + ": cannot connect: " + failure);
  return fd_ >= 0;
}

bool SickLms::sendTelegram(const char* body) {
  std::string frame;
  frame.reserve(std::strlen(body) + 2);
  frame += cola::kStx;
  frame += body;
  frame += cola::kEtx;
  size_t sent = 0;
  while (sent < frame.size()) {
    const ssize_t n = ::send(fd_, frame.data() + sent, frame.size() - sent, MSG_NOSIGNAL);
    if (n < 0 && errno == EAGAIN) {
      pollfd out{fd_, POLLOUT, 0};
      if (::poll(&out, 1, static_cast<int>(options_.replyTimeout * 1000)) <= 0) return false;
      continue;
    }
    if (n <= 0) return false;
    sent += static_cast<size_t>(n);
  }
  return true;
}

// Waits for the answer to `request`, whose body starts with `answer`; other telegrams (a scan
// still streaming from before) are passed over.
bool SickLms::handshake() {
  inbox_.clear();
  std::string body;
  const auto ask = [&](const std::string& request, const char* answer, const char* okValue) {
    if (!sendTelegram(request.c_str())) {
      setHealth(ScannerHealth::Disconnected, device_ + ": cannot send '" + request + "'");
      return false;
    }
    const double deadline = now() + options_.replyTimeout;
    for (;;) {
      switch (readTelegram(body, deadline)) {
        case Read::Stopped: return false;
        case Read::Closed:
          setHealth(ScannerHealth::Disconnected, device_ + ": connection closed while waiting for the answer to '" + request + "'");
          return false;
        case Read::Timeout:
          setHealth(ScannerHealth::Disconnected, device_ + ": no answer to '" + request + "' within " +
                                                    std::to_string(options_.replyTimeout) + " s");
          return false;
        case Read::Telegram: break;
      }
      if (body.starts_with("sFA")) {
        setHealth(ScannerHealth::Disconnected, device_ + ": the scanner refused '" + request + "' with error " + body.substr(3));
        return false;
      }
      if (!body.starts_with(answer)) continue;
      if (body == std::string(answer) + " " + okValue) return true;
      setHealth(ScannerHealth::Disconnected, device_ + ": '" + request + "' answered '" + body + "'");
      return false;
    }
  };
  // Login as "authorized client" (level 03), then subscribe to every scan.
  return ask("sMN SetAccessMode 03 " + options_.password, "sAN SetAccessMode", "1") &&
         ask("sEN LMDscandata 1", "sEA LMDscandata", "1");
}

void SickLms::stream() {
  std::string body;
  body.reserve(kMaxTelegram);
  lastScan_ = now();
  double deadline = lastScan_ + options_.silentAfter;
  for (;;) {
    switch (readTelegram(body, deadline)) {
      case Read::Stopped: return;
      case Read::Closed:
        setHealth(ScannerHealth::Disconnected, device_ + ": connection lost (the scanner closed it or the link failed)");
        return;
      case Read::Timeout:
        setHealth(ScannerHealth::Silent, device_ + ": no scan for " + std::to_string(now() - lastScan_) + " s (silent after " +
                                             std::to_string(options_.silentAfter) + " s)");
        deadline = now() + options_.silentAfter;
        continue;
      case Read::Telegram:
        onTelegram(body);
        deadline = lastScan_ + options_.silentAfter;
        break;
    }
  }
}

void SickLms::onTelegram(const std::string& body) {
  if (!cola::isScanData(body)) {
    if (body.starts_with("sFA")) setHealth(ScannerHealth::BadFrame, device_ + ": the scanner reports error " + body.substr(3));
    return;  // an answer we did not wait for (sEA ...): nothing to do
  }
  LaserScan& scan = slots_[back_];
  cola::ScanHeader header;
  if (const cola::TelegramError err = cola::parseScanData(body, options_.rangeMax, scan, header)) {
    badTelegrams_.fetch_add(1, std::memory_order_relaxed);
    setHealth(err.outOfRange ? ScannerHealth::OutOfRange : ScannerHealth::BadFrame,
              device_ + ": LMDscandata field '" + err.field + "': " + err.why + " (scan dropped)");
    return;
  }
  if (header.deviceStatus == 1 || header.deviceStatus == 4) {
    setHealth(ScannerHealth::OutOfRange, device_ + ": the scanner reports device status " + std::to_string(header.deviceStatus) +
                                             (header.deviceStatus == 1 ? " (error)" : " (contamination error: clean the front screen)") +
                                             " (scan dropped)");
    return;
  }
  const double received = now();
  const uint32_t sinceScan = header.transmitUs - header.startupUs;  // device clock, wraps at 2^32 us
  scan.stamp = received - (sinceScan < 1000000 ? sinceScan * 1e-6 : 0.0);
  // Ok before the scan: whoever takes this scan then reads a health at least as new.
  if (health_.load(std::memory_order_relaxed) != ScannerHealth::Ok) setHealth(ScannerHealth::Ok, "");
  back_ = middle_.exchange(static_cast<uint8_t>(back_ | kFresh), std::memory_order_acq_rel) & kIndex;
  lastScan_ = received;
}

SickLms::Read SickLms::readTelegram(std::string& body, double deadline) {
  for (;;) {
    // Frame what is there: STX body ETX. Bytes before an STX, or an STX whose telegram is cut off
    // by the next STX, are bad framing.
    const size_t stx = inbox_.find(cola::kStx);
    if (stx == std::string::npos && !inbox_.empty()) {
      badTelegrams_.fetch_add(1, std::memory_order_relaxed);
      setHealth(ScannerHealth::BadFrame, device_ + ": " + std::to_string(inbox_.size()) + " bytes outside STX..ETX framing");
      inbox_.clear();
    } else if (stx != std::string::npos) {
      if (stx > 0) {
        badTelegrams_.fetch_add(1, std::memory_order_relaxed);
        setHealth(ScannerHealth::BadFrame, device_ + ": " + std::to_string(stx) + " bytes outside STX..ETX framing");
        inbox_.erase(0, stx);
      }
      const size_t etx = inbox_.find(cola::kEtx, 1);
      const size_t nextStx = inbox_.find(cola::kStx, 1);
      if (nextStx != std::string::npos && (etx == std::string::npos || nextStx < etx)) {
        badTelegrams_.fetch_add(1, std::memory_order_relaxed);
        setHealth(ScannerHealth::BadFrame, device_ + ": a telegram cut off by the next STX (no ETX)");
        inbox_.erase(0, nextStx);
        continue;
      }
      if (etx != std::string::npos) {
        body.assign(inbox_, 1, etx - 1);
        inbox_.erase(0, etx + 1);
        return Read::Telegram;
      }
      if (inbox_.size() > kMaxTelegram) {
        badTelegrams_.fetch_add(1, std::memory_order_relaxed);
        setHealth(ScannerHealth::BadFrame, device_ + ": a telegram longer than 64 KiB without ETX");
        inbox_.clear();
      }
    }
    const double left = deadline - now();
    if (left <= 0) return Read::Timeout;
    pollfd fds[2] = {{fd_, POLLIN, 0}, {wake_, POLLIN, 0}};
    const int rc = ::poll(fds, 2, static_cast<int>(std::ceil(left * 1000)));
    if (stop_.load()) return Read::Stopped;
    if (rc < 0 && errno != EINTR) return Read::Closed;
    if (rc <= 0) continue;
    char chunk[16 * 1024];
    const ssize_t n = ::recv(fd_, chunk, sizeof chunk, 0);
    if (n == 0) return Read::Closed;
    if (n < 0) {
      if (errno == EAGAIN || errno == EINTR) continue;
      return Read::Closed;
    }
    inbox_.append(chunk, static_cast<size_t>(n));
  }
}

}  // namespace labseq::platform
