#include "devices/arm/ati_netft.hpp"

#include <netdb.h>
#include <poll.h>
#include <sys/eventfd.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>

#include "devices/common/copy_text.hpp"

namespace labseq::arm {

namespace rdt {

namespace {
void put16(uint8_t* p, uint16_t v) {
  p[0] = static_cast<uint8_t>(v >> 8);
  p[1] = static_cast<uint8_t>(v);
}
void put32(uint8_t* p, uint32_t v) {
  for (int i = 0; i < 4; ++i) p[i] = static_cast<uint8_t>(v >> (24 - 8 * i));
}
uint32_t get32(const uint8_t* p) {
  return uint32_t{p[0]} << 24 | uint32_t{p[1]} << 16 | uint32_t{p[2]} << 8 | uint32_t{p[3]};
}
}  // namespace

std::array<uint8_t, kRequestSize> request(uint16_t command, uint32_t sampleCount) {
  std::array<uint8_t, kRequestSize> out{};
  put16(out.data(), kHeader);
  put16(out.data() + 2, command);
  put32(out.data() + 4, sampleCount);
  return out;
}

bool decode(const uint8_t* data, size_t size, Record& out) {
  if (size != kRecordSize) return false;
  out.rdtSequence = get32(data);
  out.ftSequence = get32(data + 4);
  out.status = get32(data + 8);
  for (int i = 0; i < 6; ++i) out.counts[i] = static_cast<int32_t>(get32(data + 12 + 4 * i));
  return true;
}

void encode(const Record& record, uint8_t* out) {
  put32(out, record.rdtSequence);
  put32(out + 4, record.ftSequence);
  put32(out + 8, record.status);
  for (int i = 0; i < 6; ++i) put32(out + 12 + 4 * i, static_cast<uint32_t>(record.counts[i]));
}

}  // namespace rdt

namespace {
double steadyNow() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}
std::string seconds(double s) {
  char text[32];
  std::snprintf(text, sizeof text, "%.3f s", s);
  return text;
}
}  // namespace

Result<std::unique_ptr<AtiNetFt>> AtiNetFt::start(AtiNetFtOptions options) {
  const std::string who = "ATI Net F/T '" + options.name + "'";
  if (options.host.empty()) return Error{ErrorCode::Invalid, who + ": no host address"};
  if (options.port == 0) return Error{ErrorCode::Invalid, who + ": port 0"};
  for (double c : {options.countsPerForce, options.countsPerTorque})
    if (!(c > 0) || !std::isfinite(c))
      return Error{ErrorCode::Invalid, who + ": counts per force/torque must be positive numbers (the calibration's cfgcpf/cfgcpt), got " +
                                           std::to_string(c)};
  for (double r : {options.forceRange, options.torqueRange})
    if (!(r > 0) || !std::isfinite(r)) return Error{ErrorCode::Invalid, who + ": the rated force/torque range must be positive"};
  for (double s : {options.silentAfter, options.restartEvery})
    if (!(s > 0) || !std::isfinite(s)) return Error{ErrorCode::Invalid, who + ": timeouts must be positive seconds"};
  std::unique_ptr<AtiNetFt> ft(new AtiNetFt(std::move(options)));
  ft->wake_ = ::eventfd(0, EFD_CLOEXEC | EFD_NONBLOCK);
  if (ft->wake_ < 0) return Error{ErrorCode::Io, ft->device_ + ": eventfd: " + std::strerror(errno)};
  if (!ft->openSocket()) return Error{ErrorCode::Io, ft->why()};
  ft->thread_ = std::thread([p = ft.get()] { p->run(); });
  return ft;
}

AtiNetFt::AtiNetFt(AtiNetFtOptions options) : options_(std::move(options)) {
  device_ = "ATI Net F/T '" + options_.name + "' at " + options_.host + ":" + std::to_string(options_.port);
  why_ = device_ + ": no record yet";
}

AtiNetFt::~AtiNetFt() {
  stop_.store(true);
  if (wake_ >= 0) {
    const uint64_t one = 1;
    (void)!::write(wake_, &one, sizeof one);
  }
  if (thread_.joinable()) thread_.join();
  if (fd_ >= 0) {
    (void)sendRequest(rdt::kStopStreaming);
    ::close(fd_);
  }
  if (wake_ >= 0) ::close(wake_);
}

bool AtiNetFt::read(Vector6& wrench) {
  const Sample s = newest_.read();
  if (s.serial == taken_) return false;
  taken_ = s.serial;
  wrench = s.wrench;
  return true;
}

SensorHealth AtiNetFt::health() const { return health_.load(std::memory_order_acquire); }

std::string AtiNetFt::why() const {
  std::lock_guard lock(whyMutex_);
  return why_;
}

void AtiNetFt::healthDetail(char* out, std::size_t size) const {
  std::lock_guard lock(whyMutex_);
  copyText(why_, out, size);
}

void AtiNetFt::setHealth(SensorHealth health, const std::string& why) {
  {
    std::lock_guard lock(whyMutex_);
    why_ = why;
  }
  health_.store(health, std::memory_order_release);
}

// A connected UDP socket: only the sensor's datagrams arrive, and an ICMP "port unreachable"
// comes back as ECONNREFUSED, which is how a sensor that is gone shows.
bool AtiNetFt::openSocket() {
  addrinfo hints{};
  hints.ai_family = AF_UNSPEC;
  hints.ai_socktype = SOCK_DGRAM;
  addrinfo* found = nullptr;
  const std::string port = std::to_string(options_.port);
  if (int rc = ::getaddrinfo(options_.host.c_str(), port.c_str(), &hints, &found); rc != 0) {
    setHealth(SensorHealth::Disconnected, device_ + ": cannot resolve the host: " + ::gai_strerror(rc));
    return false;
  }
  std::string failure = "no address";
  for (addrinfo* a = found; a && fd_ < 0; a = a->ai_next) {
    const int fd = ::socket(a->ai_family, a->ai_socktype | SOCK_NONBLOCK | SOCK_CLOEXEC, a->ai_protocol);
    if (fd < 0 || ::connect(fd, a->ai_addr, a->ai_addrlen) < 0) {
      failure = std::strerror(errno);
      if (fd >= 0) ::close(fd);
      continue;
    }
    fd_ = fd;
  }
  ::freeaddrinfo(found);
  if (fd_ < 0) setHealth(SensorHealth::Disconnected, device_ + ": cannot open a UDP socket to it: " + failure);
  return fd_ >= 0;
}

bool AtiNetFt::sendRequest(uint16_t command) {
  const auto bytes = rdt::request(command, 0);
  return ::send(fd_, bytes.data(), bytes.size(), 0) == static_cast<ssize_t>(bytes.size());
}

void AtiNetFt::run() {
  double lastRecord = steadyNow();
  double lastRequest = -1e9;
  uint8_t datagram[2048];
  while (!stop_.load()) {
    const double now = steadyNow();
    const bool quiet = now - lastRecord > options_.silentAfter;
    const SensorHealth h = health_.load();
    if (quiet && h != SensorHealth::Silent && h != SensorHealth::Disconnected)
      setHealth(SensorHealth::Silent, device_ + ": no RDT record for " + seconds(now - lastRecord) + " (silent after " +
                                          seconds(options_.silentAfter) + ")");
    if ((quiet || !haveSequence_) && now - lastRequest >= options_.restartEvery) {
      haveSequence_ = false;  // a restarted sensor counts from 1 again
      if (!sendRequest(rdt::kStartRealtime) && errno == ECONNREFUSED)
        setHealth(SensorHealth::Disconnected, device_ + ": unreachable (port unreachable: no RDT server answering)");
      lastRequest = now;
    }
    pollfd fds[2] = {{fd_, POLLIN, 0}, {wake_, POLLIN, 0}};
    const double wait = quiet ? options_.restartEvery : options_.silentAfter - (now - lastRecord);
    if (::poll(fds, 2, static_cast<int>(std::ceil(std::max(wait, 0.001) * 1000))) <= 0 || fds[1].revents) continue;
    for (;;) {
      const ssize_t n = ::recv(fd_, datagram, sizeof datagram, 0);
      if (n < 0) {
        if (errno == ECONNREFUSED)
          setHealth(SensorHealth::Disconnected, device_ + ": unreachable (port unreachable: no RDT server answering)");
        break;
      }
      if (onDatagram(datagram, static_cast<size_t>(n))) lastRecord = steadyNow();
    }
  }
}

// True when a new record arrived (the sensor is talking), whether or not it could be used.
bool AtiNetFt::onDatagram(const uint8_t* data, size_t size) {
  rdt::Record r;
  if (!rdt::decode(data, size, r)) {
    setHealth(SensorHealth::BadFrame, device_ + ": a datagram of " + std::to_string(size) + " bytes; RDT records are 36 (record dropped)");
    return false;
  }
  if (haveSequence_) {
    const int32_t ahead = static_cast<int32_t>(r.rdtSequence - lastSequence_);
    if (ahead <= 0) return false;  // a duplicate or reordered datagram: older than what we have
    lost_.fetch_add(static_cast<uint32_t>(ahead - 1), std::memory_order_relaxed);
  }
  haveSequence_ = true;
  lastSequence_ = r.rdtSequence;
  if (r.status != 0) {
    char word[16];
    std::snprintf(word, sizeof word, "0x%08X", r.status);
    setHealth(SensorHealth::Saturated, device_ + ": status word " + word +
                                           " (an error or a saturated gauge; the manual's status table says which) (record dropped)");
    return true;
  }
  Vector6 wrench;
  for (int i = 0; i < 3; ++i) {
    wrench[i] = r.counts[i] / options_.countsPerForce;
    wrench[i + 3] = r.counts[i + 3] / options_.countsPerTorque;
  }
  const double force = wrench.head<3>().cwiseAbs().maxCoeff(), torque = wrench.tail<3>().cwiseAbs().maxCoeff();
  if (force > options_.forceRange || torque > options_.torqueRange) {
    char text[160];
    std::snprintf(text, sizeof text, ": %.1f N / %.2f Nm beyond the rated %.0f N / %.1f Nm (record dropped)", force, torque,
                  options_.forceRange, options_.torqueRange);
    setHealth(SensorHealth::Saturated, device_ + text);
    return true;
  }
  // Ok before the sample: whoever reads this sample then reads a health at least as new.
  if (health_.load(std::memory_order_relaxed) != SensorHealth::Ok) setHealth(SensorHealth::Ok, "");
  newest_.write(Sample{wrench, ++published_});
  return true;
}

}  // namespace labseq::arm
