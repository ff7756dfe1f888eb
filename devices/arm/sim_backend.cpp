#include "devices/arm/sim_backend.hpp"

#include "devices/arm/kinematics.hpp"

#include <cmath>

namespace labseq::arm {

SimArm::SimArm(const ArmModel& m, const SimWorld& world, const Joints& q0, SimConfig c)
    : model_(m), world_(world), cfg_(c), q_(q0), qCmd_(q0), rng_(c.seed | 1) {
  gripper_.width = cfg_.gripperOpenWidth;
  bias_.head<3>().setConstant(cfg_.ftsBias);
}

void SimArm::commandJoints(const Joints& q, const Joints& /*qd*/) { qCmd_ = q; }

double SimArm::gauss() {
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

void SimArm::readWrench(Vector6& w) {
  w = contact_ + bias_;
  for (int i = 0; i < 6; ++i) w[i] += gauss() * (i < 3 ? cfg_.ftsNoise : 0.1 * cfg_.ftsNoise);
}

void SimArm::endPeriod(double dt) {
  t_ += dt;
  if (!brakes_) q_ += (qCmd_ - q_) * (1.0 - std::exp(-dt / cfg_.jointLag));
  bias_.head<3>().array() += cfg_.ftsDrift * dt;
  // Contact: penalty force at the TCP from every penetrated plane (point contact: no torque).
  const Eigen::Isometry3d tcp = forward(model_, q_);
  Eigen::Vector3d f = Eigen::Vector3d::Zero();
  for (const auto& p : world_.planes) {
    const double depth = -p.normal.dot(tcp.translation() - p.point);
    if (depth > 0) f += p.stiffness * depth * p.normal;
  }
  contact_.head<3>() = tcp.linear().transpose() * f;
  contact_.tail<3>().setZero();
  // Gripper: moves at constant speed; closing stops on an object between the fingers.
  const double target = gripperClose_ ? 0.0 : cfg_.gripperOpenWidth;
  double stopAt = target;
  if (gripperClose_) {
    for (const auto& o : world_.objects)
      if ((o.position - tcp.translation()).norm() < o.capture && o.width < gripper_.width + 1e-9)
        stopAt = std::max(stopAt, o.width);
  }
  const double step = cfg_.gripperSpeed * dt;
  const double d = stopAt - gripper_.width;
  gripper_.width = std::abs(d) <= step ? stopAt : gripper_.width + std::copysign(step, d);
  gripper_.moving = gripper_.width != stopAt;
  gripper_.grasped = gripperClose_ && !gripper_.moving && stopAt > 0.0;
}

}  // namespace labseq::arm
