// Frame layout of the drive and gyro nodes (docs/platform.md, "CAN frames"). Little-endian.
#pragma once

#include "devices/platform/can_bus.hpp"

namespace labseq::platform::can {

inline constexpr uint32_t kDriveStop = 0x100;     // controller -> drive, DLC 1: reason code
inline constexpr uint32_t kDriveCommand = 0x101;  // controller -> drive, DLC 8: int32 wR, int32 wL
inline constexpr uint32_t kOdometry = 0x181;      // drive -> controller, DLC 8: int32 wR, int32 wL
inline constexpr uint32_t kGyro = 0x182;          // gyro -> controller, DLC 5: int32 rate, uint8 seq
inline constexpr double kWheelScale = 1e-5;       // rad/s per LSB of a wheel speed
inline constexpr double kGyroScale = 1e-6;        // rad/s per LSB of the gyro rate

CanFrame driveCommand(double omegaRight, double omegaLeft);
CanFrame driveStop(uint8_t reason);
CanFrame odometry(double omegaRight, double omegaLeft);
CanFrame gyro(double rate, uint8_t sequence);
// Decoders check identifier and DLC.
bool decodeWheels(const CanFrame& f, uint32_t id, double& omegaRight, double& omegaLeft);
bool decodeGyro(const CanFrame& f, double& rate);
bool decodeGyro(const CanFrame& f, double& rate, uint8_t& sequence);

}  // namespace labseq::platform::can
