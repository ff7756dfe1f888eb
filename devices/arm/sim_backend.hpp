#pragma once
// Simulated arm for dry runs and tests, as three backends: the joints follow the command with a
// first-order lag (SimArm: ArmBackend), a wrist force/torque sensor with bias, drift and noise on
// the contact with planar surfaces (SimForceTorque), and a parallel gripper that closes on objects
// placed in the world (SimGripper). SimArm owns the other two and advances them every period.
#include "devices/arm/backend.hpp"
#include "devices/arm/force_torque.hpp"
#include "devices/arm/gripper.hpp"
#include "devices/arm/pa10_model.hpp"

#include <array>
#include <cstddef>
#include <cstdint>
#include <functional>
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
  double ftsNoise = 0.05;          // N (and a tenth of it in Nm) standard deviation
  double ftsDrift = 0.01;          // N/s bias drift on every force axis
  double ftsBias = 0.3;            // N initial bias on every force axis
  double ftsTorqueBias = 0.0;      // Nm initial bias on every torque axis
  double ftsTorqueDrift = 0.0;     // Nm/s bias drift on every torque axis
  double gripperOpenWidth = 0.08; // m
  double gripperSpeed = 0.1;       // m/s
  uint64_t seed = 1;
};

// The wrist sensor: raw readings = contact wrench + bias (drifting) + noise, a sample per period.
class SimForceTorque final : public ForceTorqueSensor {
 public:
  SimForceTorque(const Vector6& contact, const SimConfig& c);
  bool read(Vector6& wrench) override;
  SensorHealth health() const override { return SensorHealth::Ok; }
  void advance(double dt);  // the bias drifts
  const Vector6& bias() const { return bias_; }

 private:
  double gauss();
  const Vector6& contact_;
  Vector6 bias_, drift_;
  double noise_;
  uint64_t rng_;
};

// The parallel gripper: the fingers move at constant speed; closing stops on an object.
class SimGripper final : public Gripper {
 public:
  SimGripper(const SimWorld& world, const SimConfig& c);
  void command(bool close) override { close_ = close; }
  GripperReading read() const override { return state_; }
  GripperHealth health() const override { return GripperHealth::Ok; }
  void advance(double dt, const Eigen::Vector3d& tcp);
  // The object between the fingers slips out (the dry run's fault TubeDropped): they close fully.
  void slip() { heldWidth_ = 0; }

 private:
  const SimWorld& world_;
  double openWidth_, speed_;
  bool close_ = false;
  double heldWidth_ = 0;  // m: the object the fingers closed on, carried with them until they open
  GripperReading state_;
};

class SimArm final : public ArmBackend {
 public:
  SimArm(const ArmModel& m, const SimWorld& world, const Joints& q0, SimConfig c = {});
  SimArm(const SimArm&) = delete;  // the sensor and the gripper refer to its members
  SimArm& operator=(const SimArm&) = delete;
  void readJoints(Joints& q) override { q = q_; }
  void commandJoints(const Joints& q, const Joints& qd) override;
  void setBrakes(bool engaged) override { brakes_ = engaged; }
  bool brakesEngaged() const override { return brakes_; }
  void endPeriod(double dt) override;
  bool protectiveStop(char* why, std::size_t size) override;

  // The world the arm moves in, asked at the end of every period with the TCP reached: false with
  // why is a collision, and the arm makes its protective stop. A lab's physics sets it (lab::SimLab).
  using Guard = std::function<bool(const Eigen::Isometry3d& tcp, char* why, std::size_t size)>;
  void setGuard(Guard guard) { guard_ = std::move(guard); }

  SimForceTorque& forceTorque() { return fts_; }
  SimGripper& gripper() { return gripper_; }
  const SimGripper& gripper() const { return gripper_; }
  // Contact wrench without sensor errors (for tests).
  Vector6 trueWrench() const { return contact_; }
  double time() const { return t_; }

 private:
  ArmModel model_;
  const SimWorld& world_;
  SimConfig cfg_;
  Joints q_, qCmd_;
  bool brakes_ = false;
  Vector6 contact_ = Vector6::Zero();
  SimForceTorque fts_;
  SimGripper gripper_;
  double t_ = 0;
  Guard guard_;
  std::array<char, 200> stopWhy_{};  // the protective stop not yet reported
  bool stopped_ = false;
};

}  // namespace labseq::arm
