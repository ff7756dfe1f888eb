// CoLa A telegrams of SICK LMS1xx/LMS5xx-class scanners (SICK "Telegram Listing" LMS1xx/LMS5xx,
// the LMDscandata section): ASCII between STX (0x02) and ETX (0x03), fields separated by one
// space, numbers in hex unless they carry a sign (+/-: decimal). Pure functions, no socket: the
// driver (sick_lms.hpp) frames the stream, these read one telegram body.
#pragma once

#include <cstdint>
#include <string_view>

#include "devices/platform/laser_scan.hpp"

namespace labseq::platform::cola {

constexpr char kStx = 0x02;
constexpr char kEtx = 0x03;

// What an LMDscandata telegram says beside its beams.
struct ScanHeader {
  uint32_t serial = 0;
  uint16_t deviceStatus = 0;  // 0 ok, 1 error, 2 contamination warning, 4 contamination error
  uint32_t telegramCounter = 0;
  uint32_t scanCounter = 0;
  uint32_t startupUs = 0;   // device clock (us since power-on) at the scan
  uint32_t transmitUs = 0;  // device clock at transmission
  double scanFrequency = 0;  // Hz
};

// Why a telegram was refused, as static text so that refusing allocates nothing.
struct TelegramError {
  const char* field = nullptr;  // the field that failed
  const char* why = nullptr;
  bool outOfRange = false;      // well-formed, but a value the driver cannot accept
  explicit operator bool() const { return why != nullptr; }
};

// True when `body` (between STX and ETX) is a scan: "sRA LMDscandata ..." or "sSN LMDscandata ...".
bool isScanData(std::string_view body);

// Reads the body of an LMDscandata telegram: ranges (m) from DIST1, intensities from RSSI1 (the
// device's scale), angles in the robot's convention (0 straight ahead, counter-clockwise; SICK's
// 90 degrees is straight ahead). A beam beyond rangeMax reads 0 (nothing seen), like no echo.
// Fills scan.stamp with 0: the driver stamps it. Allocates nothing.
TelegramError parseScanData(std::string_view body, float rangeMax, LaserScan& scan, ScanHeader& header);

}  // namespace labseq::platform::cola
