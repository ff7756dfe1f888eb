// LMDscandata telegrams as a SICK LMS1xx/LMS5xx writes them (SICK "Telegram Listing" LMS1xx/LMS5xx,
// section on LMDscandata, the sRA/sSN answer's field table), for the driver's tests and benchmark.
#pragma once

#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

namespace labseq::test {

struct ScanSpec {
  uint32_t scanCounter = 1;
  uint32_t deviceStatus = 0;               // second status field: 0 ok, 1 error, ...
  int32_t startAngle = -450000;            // 1/10000 deg: LMS1xx, -45 deg
  uint32_t step = 5000;                    // 1/10000 deg: 0.5 deg
  std::string scale = "3F800000";          // IEEE 754 float as hex: 1.0
  std::vector<uint32_t> ranges;            // mm
  std::vector<uint32_t> rssi;              // empty: no RSSI1 channel
  bool rssi8Bit = true;                    // RSSI1 as an 8-bit channel (LMS1xx default) or a 16-bit one
};

inline std::string hex(uint32_t v) {
  char text[16];
  std::snprintf(text, sizeof text, "%X", v);
  return text;
}

// The part of a channel after its name.
inline std::string channel(const char* name, const ScanSpec& s, const std::vector<uint32_t>& data) {
  std::string out = std::string(name) + " " + s.scale + " 00000000 " + hex(static_cast<uint32_t>(s.startAngle)) + " " + hex(s.step) +
                    " " + hex(static_cast<uint32_t>(data.size()));
  for (uint32_t v : data) out += " " + hex(v);
  return out;
}

// The body of an sSN LMDscandata telegram (no STX/ETX).
inline std::string scanBody(const ScanSpec& s) {
  std::string out = "sSN LMDscandata 1 1 89A61D 0 " + hex(s.deviceStatus) + " " + hex(s.scanCounter + 7) + " " + hex(s.scanCounter) +
                    " 5F5E100 5F5E1F4 0 0 0 0 0 1388 168 0 ";
  const bool rssi16 = !s.rssi.empty() && !s.rssi8Bit;
  out += rssi16 ? "2 " : "1 ";
  out += channel("DIST1", s, s.ranges);
  if (rssi16) out += " " + channel("RSSI1", s, s.rssi);
  if (!s.rssi.empty() && s.rssi8Bit) out += " 1 " + channel("RSSI1", s, s.rssi);
  else out += " 0";
  out += " 0 0 0 0 0";  // no position, name, comment, time, event blocks
  return out;
}

inline std::string frame(const std::string& body) { return "\x02" + body + "\x03"; }

// A 541-beam LMS1xx scan (270 deg at 0.5 deg) with ranges 1000 + i mm and RSSI i % 256.
inline ScanSpec lms1xxScan(uint32_t counter) {
  ScanSpec s;
  s.scanCounter = counter;
  for (uint32_t i = 0; i < 541; ++i) {
    s.ranges.push_back(1000 + i);
    s.rssi.push_back(i % 256);
  }
  return s;
}

}  // namespace labseq::test
