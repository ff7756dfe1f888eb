#pragma once
// Simulated arm for dry runs and tests: joints follow the command with a first-order lag, a
// wrist FTS with noise, drift and contact with planar surfaces, and a parallel gripper that
// closes on objects placed in the world.
#include "devices/arm/backend.hpp"
#include "devices/arm/pa10_model.hpp"

#include <cstdint>
#include <vector>

namespace labseq::arm {

struct SimWorld {
  // A rigid plane: `normal` (base frame, unit) points out of the material into free space.
  struct Plane {
    Eigen::Vector3d point, normal;
    double stiffness;  // N/m
  };
  // Something the gripper can close on: grasped if the TCP is within `capture` of `position`.
  struct Object {
    Eigen::Vector3d position;
    double width;    // m across the fingers
    double capture;  // m
  };
  std::vector<Plane> planes;   // set up before the run; only read during steps
  std::vector<Object> objects;
  void addPlane(const Eigen::Vector3d& point, const Eigen::Vector3d& normal, double stiffness = 5000.0) {
    planes.push_back({point, normal.normalized(), stiffness});
  }
  void addObject(const Eigen::Vector3d& position, double width, double capture = 0.01) {
    objects.push_back({position, width, capture});
  }
};

struct SimConfig {
  double jointLag = 0.005;         // s, first-order time constant of the joint servos
  double ftsNoise = 0.05;          // N (and 0.005 Nm) standard deviation
  double ftsDrift = 0.01;          // N/s bias drift
  double ftsBias = 0.3;            // N initial bias on every force axis
  double gripperOpenWidth = 0.08; // m
  double gripperSpeed = 0.1;       // m/s
  uint64_t seed = 1;
};

class SimArm final : public ArmBackend {
 public:
  SimArm(const ArmModel& m, const SimWorld& world, const Joints& q0, SimConfig c = {});
  void readJoints(Joints& q) override { q = q_; }
  void commandJoints(const Joints& q, const Joints& qd) override;
  void setBrakes(bool engaged) override { brakes_ = engaged; }
  bool brakesEngaged() const override { return brakes_; }
  void readWrench(Vector6& w) override;
  void commandGripper(bool close) override { gripperClose_ = close; }
  GripperState readGripper() const override { return gripper_; }
  void endPeriod(double dt) override;

  // Contact wrench without sensor errors (for tests).
  Vector6 trueWrench() const { return contact_; }
  double time() const { return t_; }

 private:
  double gauss();
  ArmModel model_;
  const SimWorld& world_;
  SimConfig cfg_;
  Joints q_, qCmd_;
  bool brakes_ = false;
  bool gripperClose_ = false;
  GripperState gripper_;
  Vector6 contact_ = Vector6::Zero();
  Vector6 bias_ = Vector6::Zero();
  uint64_t rng_;
  double t_ = 0;
};

}  // namespace labseq::arm
