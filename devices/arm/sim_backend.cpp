#include "devices/arm/sim_backend.hpp"

#include "devices/arm/kinematics.hpp"
#include "devices/common/copy_text.hpp"

#include <cmath>

namespace labseq::arm {

SimForceTorque::SimForceTorque(const Vector6& contact, const SimConfig& c) : contact_(contact), noise_(c.ftsNoise), rng_(c.seed | 1) {
  bias_ << c.ftsBias, c.ftsBias, c.ftsBias, c.ftsTorqueBias, c.ftsTorqueBias, c.ftsTorqueBias;
  drift_ << c.ftsDrift, c.ftsDrift, c.ftsDrift, c.ftsTorqueDrift, c.ftsTorqueDrift, c.ftsTorqueDrift;
}

double SimForceTorque::gauss() {
  // xorshift64* and the sum of 4 uniforms (close enough to a normal, no allocation, no libm).
  double sum = 0;
  for (int i = 0; i < 4; ++i) {
    rng_ ^= rng_ >> 12;
    rng_ ^= rng_ << 25;
    rng_ ^= rng_ >> 27;
    sum += static_cast<double>((rng_ * 2685821657736338717ull) >> 11) * 0x1.0p-53;
  }
  return (sum - 2.0) * std::sqrt(3.0);  // variance of a U(0,1) sum of 4 is 1/3
}

bool SimForceTorque::read(Vector6& wrench) {
  wrench = contact_ + bias_;
  for (int i = 0; i < 6; ++i) wrench[i] += gauss() * (i < 3 ? noise_ : 0.1 * noise_);
  return true;
}

void SimForceTorque::advance(double dt) { bias_ += drift_ * dt; }

SimGripper::SimGripper(const SimWorld& world, const SimConfig& c) : world_(world), openWidth_(c.gripperOpenWidth), speed_(c.gripperSpeed) {
  state_.width = openWidth_;
}

void SimGripper::advance(double dt, const Eigen::Vector3d& tcp) {
  const double target = close_ ? 0.0 : openWidth_;
  double stopAt = target;
  if (!close_) heldWidth_ = 0;
  if (close_ && heldWidth_ > 0) stopAt = heldWidth_;  // it moves with the fingers: no longer where it was grasped
  if (close_ && heldWidth_ == 0) {
    for (const auto& o : world_.objects)
      if ((o.position - tcp).norm() < o.capture && o.width < state_.width + 1e-9) stopAt = std::max(stopAt, o.width);
  }
  const double step = speed_ * dt;
  const double d = stopAt - state_.width;
  state_.width = std::abs(d) <= step ? stopAt : state_.width + std::copysign(step, d);
  state_.moving = state_.width != stopAt;
  state_.grasped = close_ && !state_.moving && stopAt > 0.0;
  if (state_.grasped) heldWidth_ = stopAt;
}

SimArm::SimArm(const ArmModel& m, const SimWorld& world, const Joints& q0, SimConfig c)
    : model_(m), world_(world), cfg_(c), q_(q0), qCmd_(q0), fts_(contact_, cfg_), gripper_(world, cfg_) {}

void SimArm::commandJoints(const Joints& q, const Joints& /*qd*/) { qCmd_ = q; }

bool SimArm::protectiveStop(char* why, std::size_t size) {
  if (!stopped_) return false;
  stopped_ = false;
  copyText(stopWhy_.data(), why, size);
  return true;
}

void SimArm::endPeriod(double dt) {
  t_ += dt;
  if (!brakes_) q_ += (qCmd_ - q_) * (1.0 - std::exp(-dt / cfg_.jointLag));
  fts_.advance(dt);
  // Contact: penalty force at the TCP from every penetrated plane (point contact: no torque).
  const Eigen::Isometry3d tcp = forward(model_, q_);
  Eigen::Vector3d f = Eigen::Vector3d::Zero();
  for (const auto& p : world_.planes) {
    const double depth = -p.normal.dot(tcp.translation() - p.point);
    if (depth > 0) f += p.stiffness * depth * p.normal;
  }
  contact_.head<3>() = tcp.linear().transpose() * f;
  contact_.tail<3>().setZero();
  gripper_.advance(dt, tcp.translation());
  if (guard_ && !stopped_ && !guard_(tcp, stopWhy_.data(), stopWhy_.size())) stopped_ = true;
}

}  // namespace labseq::arm
