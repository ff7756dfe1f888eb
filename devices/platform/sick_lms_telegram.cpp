#include "devices/platform/sick_lms_telegram.hpp"

#include <bit>
#include <cmath>
#include <numbers>

namespace labseq::platform::cola {

namespace {

// Walks the space-separated fields of one telegram body.
class Fields {
 public:
  explicit Fields(std::string_view body) : rest_(body) {}

  bool next(std::string_view& field) {
    if (rest_.empty()) return false;
    const size_t end = rest_.find(' ');
    field = rest_.substr(0, end);
    rest_ = end == std::string_view::npos ? std::string_view{} : rest_.substr(end + 1);
    return !field.empty();
  }

 private:
  std::string_view rest_;
};

// One unsigned field: hex, or decimal after '+'. False on anything else or beyond 32 bits.
bool toUnsigned(std::string_view text, uint32_t& out) {
  if (text.empty() || text.size() > 11) return false;
  uint64_t v = 0;
  if (text[0] == '+') {
    if (text.size() == 1) return false;
    for (char c : text.substr(1)) {
      if (c < '0' || c > '9') return false;
      v = v * 10 + static_cast<uint64_t>(c - '0');
    }
  } else {
    if (text.size() > 8) return false;
    for (char c : text) {
      int d;
      if (c >= '0' && c <= '9') d = c - '0';
      else if (c >= 'A' && c <= 'F') d = c - 'A' + 10;
      else if (c >= 'a' && c <= 'f') d = c - 'a' + 10;
      else return false;
      v = v * 16 + static_cast<uint64_t>(d);
    }
  }
  if (v > UINT32_MAX) return false;
  out = static_cast<uint32_t>(v);
  return true;
}

constexpr double kDeg = std::numbers::pi / 180.0;
constexpr int kMaxEncoders = 8;
constexpr int kMaxChannels = 8;

struct Channel {
  bool present = false;
  float scale = 0, offset = 0;
  int32_t startAngle = 0;  // 1/10000 deg
  uint32_t step = 0;       // 1/10000 deg
  int count = 0;
};

class Parser {
 public:
  Parser(std::string_view body, float rangeMax, LaserScan& scan, ScanHeader& header)
      : fields_(body), rangeMax_(rangeMax), scan_(scan), header_(header) {}

  TelegramError run() {
    std::string_view f;
    if (!fields_.next(f) || (f != "sRA" && f != "sSN")) { bad("command type", "not sRA or sSN"); return error_; }
    if (!fields_.next(f) || f != "LMDscandata") { bad("command", "not LMDscandata"); return error_; }
    uint32_t v = 0;
    if (!number("version number", v) || !number("device number", v)) return error_;
    if (!number("serial number", header_.serial)) return error_;
    uint32_t statusHigh = 0, statusLow = 0;
    if (!number("device status", statusHigh) || !number("device status", statusLow)) return error_;
    header_.deviceStatus = static_cast<uint16_t>((statusHigh << 8) | (statusLow & 0xFF));
    if (!number("telegram counter", header_.telegramCounter) || !number("scan counter", header_.scanCounter) ||
        !number("time since start-up", header_.startupUs) || !number("time of transmission", header_.transmitUs))
      return error_;
    for (const char* name : {"digital inputs", "digital inputs", "digital outputs", "digital outputs", "reserved"})
      if (!number(name, v)) return error_;
    uint32_t scanFrequency = 0;  // 1/100 Hz
    if (!number("scan frequency", scanFrequency) || !number("measurement frequency", v)) return error_;
    header_.scanFrequency = scanFrequency / 100.0;
    uint32_t encoders = 0;
    if (!number("number of encoders", encoders)) return error_;
    if (encoders > kMaxEncoders) { range("number of encoders", "more than 8 encoders"); return error_; }
    for (uint32_t i = 0; i < 2 * encoders; ++i)
      if (!number("encoder position/speed", v)) return error_;
    // The 16-bit channels, then the 8-bit ones: the same layout; RSSI1 may be either.
    for (const char* what : {"number of 16-bit channels", "number of 8-bit channels"}) {
      uint32_t channels = 0;
      if (!number(what, channels)) return error_;
      if (channels > kMaxChannels) { range(what, "more than 8 channels"); return error_; }
      for (uint32_t c = 0; c < channels; ++c)
        if (!channel()) return error_;
    }
    // The optional blocks after the channels (position, name, comment, time, events) are not read.
    if (!dist_.present) { bad("DIST1", "no DIST1 channel in the scan"); return error_; }
    if (!rssi_.present) { bad("RSSI1", "no RSSI1 channel: enable remission output (LMDscandatacfg)"); return error_; }
    if (rssi_.count != dist_.count || rssi_.startAngle != dist_.startAngle || rssi_.step != dist_.step)
      { bad("RSSI1", "RSSI1 and DIST1 differ in start angle, angular step or number of data"); return error_; }
    scan_.stamp = 0;
    scan_.sequence = header_.scanCounter;
    scan_.count = dist_.count;
    scan_.rangeMax = rangeMax_;
    scan_.angleMin = static_cast<float>((dist_.startAngle / 10000.0 - 90.0) * kDeg);
    scan_.angleIncrement = static_cast<float>(dist_.step / 10000.0 * kDeg);
    return {};
  }

 private:
  // Record why the telegram is refused; false, so that `return bad(...)` ends a step.
  bool bad(const char* field, const char* why) { return fail(field, why, false); }
  bool range(const char* field, const char* why) { return fail(field, why, true); }
  bool fail(const char* field, const char* why, bool outOfRange) {
    error_ = {field, why, outOfRange};
    return false;
  }

  bool number(const char* field, uint32_t& out) {
    std::string_view f;
    if (!fields_.next(f)) return bad(field, "the telegram ends early");
    if (!toUnsigned(f, out)) return bad(field, "not a hex (or +decimal) number below 2^32");
    return true;
  }

  bool channel() {
    std::string_view name;
    if (!fields_.next(name)) return bad("channel name", "the telegram ends early");
    const bool isDist = name == "DIST1", isRssi = name == "RSSI1";
    Channel ch;
    uint32_t scaleBits = 0, offsetBits = 0, start = 0, count = 0;
    if (!number("scale factor", scaleBits) || !number("scale factor offset", offsetBits) ||
        !number("start angle", start) || !number("angular step", ch.step) || !number("number of data", count))
      return false;
    ch.scale = std::bit_cast<float>(scaleBits);
    ch.offset = std::bit_cast<float>(offsetBits);
    ch.startAngle = static_cast<int32_t>(start);
    if (!std::isfinite(ch.scale) || ch.scale <= 0) return range("scale factor", "not a finite positive number");
    if (!std::isfinite(ch.offset)) return range("scale factor offset", "not a finite number");
    if (count == 0 || count > static_cast<uint32_t>(LaserScan::kMaxBeams))
      return range("number of data", "0 or more beams than a LaserScan holds (1141)");
    if (ch.step == 0 || uint64_t{ch.step} * (count - 1) > 3600000)
      return range("angular step", "0 or a scan wider than 360 degrees");
    if (ch.startAngle < -1800000 || ch.startAngle > 3600000)
      return range("start angle", "outside -180..360 degrees");
    if ((isDist && dist_.present) || (isRssi && rssi_.present)) return bad("channel name", "DIST1 or RSSI1 twice");
    ch.count = static_cast<int>(count);
    ch.present = true;
    auto& out = isDist ? scan_.ranges : scan_.intensities;
    for (int i = 0; i < ch.count; ++i) {
      uint32_t raw = 0;
      if (!number("channel data", raw)) return false;
      if (!isDist && !isRssi) continue;  // another channel (DIST2, RSSI2, ...): skipped
      const float value = static_cast<float>(raw) * ch.scale + ch.offset;
      if (isDist) {
        const float metres = raw == 0 ? 0.0f : value * 0.001f;  // mm; 0 = no echo
        out[i] = metres > rangeMax_ || metres < 0 ? 0.0f : metres;
      } else {
        out[i] = value;
      }
    }
    if (isDist) dist_ = ch;
    if (isRssi) rssi_ = ch;
    return true;
  }

  Fields fields_;
  float rangeMax_;
  LaserScan& scan_;
  ScanHeader& header_;
  Channel dist_, rssi_;
  TelegramError error_;
};

}  // namespace

bool isScanData(std::string_view body) {
  return body.starts_with("sSN LMDscandata ") || body.starts_with("sRA LMDscandata ");
}

TelegramError parseScanData(std::string_view body, float rangeMax, LaserScan& scan, ScanHeader& header) {
  return Parser(body, rangeMax, scan, header).run();
}

}  // namespace labseq::platform::cola
