#pragma once
// The arm controller: one step() per control period runs the active action (trajectory sample,
// differential IK tracking, force control, gripper) against its backends: the joints and brakes
// (ArmBackend), the wrist force/torque sensor and the gripper. The same step runs
// from the 1 kHz realtime thread (RealtimeLoop) and, synchronously and as fast as the CPU
// allows, from a dry-run or test driver on simulated time.
//
// Threading: the controller itself is single-threaded. halt() and estop() are the exceptions:
// they only set atomic flags and may be called from any thread; they take effect at the start of
// the next step(), i.e. within one control period.
#include "devices/arm/backend.hpp"
#include "devices/arm/force_torque.hpp"
#include "devices/arm/gripper.hpp"
#include "devices/arm/plan_worker.hpp"
#include "devices/arm/planner.hpp"
#include "devices/arm/speed_stack.hpp"
#include "devices/common/action_status.hpp"
#include "devices/common/result.hpp"

#include <array>
#include <atomic>

namespace labseq::arm {

struct ControllerConfig {
  double dt = 0.001;               // s, control period
  double trackGain = 50.0;        // 1/s, Cartesian error feedback of the differential IK
  double settlePos = 2e-5;        // m: a Cartesian motion has arrived when the measured TCP ...
  double settleRot = 2e-4;        // rad: ... is this close to the goal
  double settleJoint = 2e-5;      // rad: same for joint motions
  double settleTimeout = 1.0;     // s after the profile ends
  double admForceGain = 0.002;   // m/s per N of force error (admittance)
  double admTorqueGain = 0.02;   // rad/s per Nm
  double admMaxLin = 0.02;       // m/s
  double admMaxAng = 0.2;        // rad/s
  double forceTolerance = 0.5;    // N / Nm: setpoint reached
  double forceHold = 0.1;         // s the setpoint must hold for fmove to succeed
  double forceTimeout = 3.0;      // s after the line ends to reach the setpoint
  double forceFilter = 0.2;       // first-order low-pass coefficient per step on the wrench
  int tareSamples = 20;           // FTS samples averaged for the tare before an fmove
};

class ArmController {
 public:
  static constexpr size_t kMessageSize = 256;
  ArmController(ArmBackend& joints, ForceTorqueSensor& forceTorque, Gripper& gripper, const ArmModel& model, ControllerConfig cfg = {});

  // ---- Starting actions (not realtime: they plan). Each validates the whole motion first and
  // refuses with the reason; nothing moves on error. They plan from the commanded configuration
  // with the current speed scale.
  Result<> startMove(const Eigen::Isometry3d& target);
  Result<> startMovej(const Eigen::Isometry3d& target);
  Result<> startMovej(const Joints& goal);
  Result<> startCircle(const Eigen::Isometry3d& via, const Eigen::Isometry3d& end);
  Result<> startFmove(const ForceSpec& force, const Eigen::Isometry3d& target);
  Result<> startApproach(const Eigen::Isometry3d& target);
  Result<> startRetreat(const Eigen::Isometry3d& target);
  Result<> startGripper(bool close);
  // An already planned motion (RealtimeLoop hands these over). Realtime-safe variant: load().
  Result<> start(const Motion& m);
  bool load(const Motion& m);  // false + message() if it cannot start now
  bool loadGripper(bool close);
  // ---- The same motions planned off the caller's thread (a server's loop, docs/server.md):
  // request* refuses at once what it can (busy, braked, emergency stop, a plan still in flight)
  // and hands the plan to the worker; pollPlan() collects it and starts the motion.
  Result<> requestMove(const Eigen::Isometry3d& target);
  Result<> requestMovej(const Eigen::Isometry3d& target);
  Result<> requestCircle(const Eigen::Isometry3d& via, const Eigen::Isometry3d& end);
  Result<> requestFmove(const ForceSpec& force, const Eigen::Isometry3d& target);
  Result<> requestApproach(const Eigen::Isometry3d& target);
  Result<> requestRetreat(const Eigen::Isometry3d& target);
  // Running while the worker plans, and once the motion has started (then step() runs it);
  // Failed when the plan or the start is refused (planFailure() says why); Idle: nothing asked.
  ActionStatus pollPlan();
  const char* planFailure() const;
  // Drops the plan in flight (nothing has moved). A new request is refused until the worker
  // has finished the dropped plan (milliseconds).
  void cancelPlan();
  bool planning() const { return planning_; }
  // Blocks until the worker has no plan in flight (an owner that may block: the dry run's loop;
  // never the realtime one). pollPlan() then answers without Running for the plan.
  void awaitPlan() const { planWorker_.wait(); }
  Result<> armStart();  // `arm start`: release the brakes
  Result<> armStop();   // `arm stop`: engage the brakes (only when idle)
  SpeedStack& speed() { return speed_; }

  // ---- Realtime side.
  ActionStatus step();
  void halt() {  // controlled stop; a plan in flight is dropped when it arrives
    planHaltReq_.store(true, std::memory_order_release);
    haltReq_.store(true, std::memory_order_release);
  }
  void estop() { estopReq_.store(true, std::memory_order_release); }  // brakes, now
  void resetEstop();  // after an emergency stop: hold where the arm is, brakes stay engaged

  // ---- Queries.
  ActionStatus state() const { return result_; }
  const char* message() const { return msg_.data(); }  // why the last action failed
  bool busy() const { return mode_ != Mode::Idle && mode_ != Mode::EStopped; }
  bool estopped() const { return mode_ == Mode::EStopped; }
  const Motion& motion() const { return motion_; }
  const PlanMargin& margin() const { return motion_.margin; }
  const Joints& joints() const { return qMeas_; }
  const Joints& commanded() const { return qCmd_; }
  Eigen::Isometry3d tcp() const;       // measured
  const Vector6& wrench() const { return wrench_; }  // tared, filtered, tool frame
  bool grasped() const { return grasped_; }
  // Reads what the fingers hold now (at start-up: a gripper may already be closed on a tube).
  void senseGripper() { grasped_ = gripper_.read().grasped; }
  double time() const { return time_; }  // s of controller time (steps * dt)
  const Planner& planner() const { return planner_; }
  const ControllerConfig& config() const { return cfg_; }

 private:
  enum class Mode : uint8_t { Idle, Tare, Run, Stopping, Settle, Gripper, EStopped };
  Result<> planned(const Result<>& st);
  Result<> request(MotionKind kind, const Eigen::Isometry3d& a, const Eigen::Isometry3d& b, const ForceSpec& force);
  void beginSegment();
  void track(double s, double sdot, bool admit);
  bool checkForceLimits();
  bool forceSensorFailed();
  void beginStop(ActionStatus result);
  void finish(ActionStatus result);
  void onProtectiveStop(const char* why, bool ran);
  template <typename... A>
  void say(const char* fmt, A... a);

  ArmBackend& backend_;
  ForceTorqueSensor& forceTorque_;
  Gripper& gripper_;
  Planner planner_;
  PlanWorker planWorker_{planner_};  // after planner_: destroyed (joined) before it
  bool planning_ = false;
  ControllerConfig cfg_;
  SpeedStack speed_;
  std::atomic<bool> haltReq_{false}, estopReq_{false}, planHaltReq_{false};

  Mode mode_ = Mode::Idle;
  const char* lastAction_ = "";     // the action this step began with, for a protective stop that ends it
  const char* gripperAction_ = "";  // "close" or "open": the gripper action that runs
  ActionStatus result_ = ActionStatus::Idle;
  ActionStatus stopResult_ = ActionStatus::Failed;
  std::array<char, kMessageSize> msg_{};
  Motion motion_{}, scratch_{};
  int seg_ = 0;
  double t_ = 0, s_ = 0, sdot_ = 0, settleT_ = 0, time_ = 0, holdT_ = 0;
  Joints qMeas_, qCmd_, qdCmd_, anchor_;
  Vector6 raw_ = Vector6::Zero(), tare_ = Vector6::Zero(), wrench_ = Vector6::Zero();
  Vector6 delta_ = Vector6::Zero();  // admittance offset in the tool frame
  Vector6 tareSum_ = Vector6::Zero();
  int tareN_ = 0;
  int limitHit_ = 0;  // 1-based joint that hit its limit during force control, 0 = none
  bool grasped_ = false;
};

}  // namespace labseq::arm
