#pragma once
// A simulated arm with its controller, stepped synchronously on simulated time.
#include "devices/arm/controller.hpp"
#include "devices/arm/sim_backend.hpp"
#include "devices/arm/transform.hpp"

namespace labseq::arm::test {

// Elbow up, tool pointing down in front of the robot: a typical working configuration.
inline Joints workQ() {
  Joints q;
  q << 0, 0.5, 0, 1.5, 0, 1.1, 0;
  return q;
}

struct Rig {
  ArmModel model = pa10Model();
  SimWorld world;
  SimArm sim;
  ArmController arm;
  explicit Rig(const Joints& q0 = workQ(), SimConfig sc = {})
      : sim(model, world, q0, sc), arm(sim, sim.forceTorque(), sim.gripper(), model) {}
  // Steps until the action is no longer running (or max_s of simulated time passed).
  ActionStatus run(double maxS = 30.0) {
    ActionStatus st = ActionStatus::Running;
    const double end = arm.time() + maxS;
    while (st == ActionStatus::Running && arm.time() < end) st = arm.step();
    return st;
  }
  // Pose relative to the current TCP: translation in the base frame, rotation about base axes.
  Eigen::Isometry3d shifted(const Eigen::Vector3d& d, const Eigen::Vector3d& rot = Eigen::Vector3d::Zero()) const {
    Eigen::Isometry3d t = arm.tcp();
    t.translation() += d;
    if (rot.norm() > 0) t.linear() = Eigen::AngleAxisd(rot.norm(), rot.normalized()).toRotationMatrix() * t.linear();
    return t;
  }
};

}  // namespace labseq::arm::test
