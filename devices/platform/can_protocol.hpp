// Frame layout of the drive and gyro nodes (docs/platform.md, "CAN frames"). Little-endian.
#pragma once

#include "platform/can_bus.hpp"

namespace labseq::platform::can {

inline constexpr uint32_t kDriveStop = 0x100;     // controller -> drive, DLC 1: reason code
inline constexpr uint32_t kDriveCommand = 0x101;  // controller -> drive, DLC 8: int32 wR, int32 wL
inline constexpr uint32_t kOdometry = 0x181;      // drive -> controller, DLC 8: int32 wR, int32 wL
inline constexpr uint32_t kGyro = 0x182;          // gyro -> controller, DLC 5: int32 rate, uint8 seq
inline constexpr double kWheelScale = 1e-5;       // rad/s per LSB of a wheel speed
inline constexpr double kGyroScale = 1e-6;        // rad/s per LSB of the gyro rate

CanFrame drive_command(double omega_right, double omega_left);
CanFrame drive_stop(uint8_t reason);
CanFrame odometry(double omega_right, double omega_left);
CanFrame gyro(double rate, uint8_t sequence);
// Decoders check identifier and DLC.
bool decode_wheels(const CanFrame& f, uint32_t id, double& omega_right, double& omega_left);
bool decode_gyro(const CanFrame& f, double& rate);

}  // namespace labseq::platform::can
