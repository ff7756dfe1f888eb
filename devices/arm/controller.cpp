#include "devices/arm/controller.hpp"

#include "devices/arm/transform.hpp"

#include <cmath>
#include <cstdio>

namespace labseq::arm {

namespace {
Eigen::Isometry3d toolOffset(const Vector6& d) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.translation() = d.head<3>();
  const double a = d.tail<3>().norm();
  if (a > 1e-12) t.linear() = Eigen::AngleAxisd(a, d.tail<3>() / a).toRotationMatrix();
  return t;
}
const char* kAxis[6] = {"fx", "fy", "fz", "tx", "ty", "tz"};
const char* healthName(SensorHealth h) {
  switch (h) {
    case SensorHealth::Ok: return "ok";
    case SensorHealth::Silent: return "silent (no samples)";
    case SensorHealth::BadFrame: return "sending bad frames";
    case SensorHealth::Disconnected: return "disconnected";
    case SensorHealth::Saturated: return "saturated";
  }
  return "?";
}
const char* healthName(GripperHealth h) {
  switch (h) {
    case GripperHealth::Ok: return "ok";
    case GripperHealth::Silent: return "silent (no answers)";
    case GripperHealth::BadFrame: return "answering with bad frames";
    case GripperHealth::Disconnected: return "disconnected";
    case GripperHealth::Fault: return "reporting a fault";
  }
  return "?";
}
}  // namespace

ArmController::ArmController(ArmBackend& joints, ForceTorqueSensor& forceTorque, Gripper& gripper, const ArmModel& model,
                             ControllerConfig cfg)
    : backend_(joints), forceTorque_(forceTorque), gripper_(gripper), planner_(model), cfg_(cfg) {
  backend_.readJoints(qMeas_);
  qCmd_ = qMeas_;
  anchor_ = qMeas_;
  qdCmd_.setZero();
}

template <typename... A>
void ArmController::say(const char* fmt, A... a) {
  std::snprintf(msg_.data(), msg_.size(), fmt, a...);
}

Eigen::Isometry3d ArmController::tcp() const { return forward(planner_.model(), qMeas_); }

// ---------------------------------------------------------------- starting actions

Result<> ArmController::planned(const Result<>& st) {
  if (!st.ok()) return st;
  return start(scratch_);
}

Result<> ArmController::startMove(const Eigen::Isometry3d& target) {
  return planned(planner_.planMove(qCmd_, target, speed_.scale(), scratch_));
}
Result<> ArmController::startMovej(const Eigen::Isometry3d& target) {
  return planned(planner_.planMovej(qCmd_, target, speed_.scale(), scratch_));
}
Result<> ArmController::startMovej(const Joints& goal) {
  return planned(planner_.planMovej(qCmd_, goal, speed_.scale(), scratch_));
}
Result<> ArmController::startCircle(const Eigen::Isometry3d& via, const Eigen::Isometry3d& end) {
  return planned(planner_.planCircle(qCmd_, via, end, speed_.scale(), scratch_));
}
Result<> ArmController::startFmove(const ForceSpec& force, const Eigen::Isometry3d& target) {
  return planned(planner_.planFmove(qCmd_, force, target, speed_.scale(), scratch_));
}
Result<> ArmController::startApproach(const Eigen::Isometry3d& target) {
  return planned(planner_.planApproach(qCmd_, target, speed_.scale(), scratch_));
}
Result<> ArmController::startRetreat(const Eigen::Isometry3d& target) {
  return planned(planner_.planRetreat(qCmd_, target, speed_.scale(), scratch_));
}

// ---------------------------------------------------------------- planning on the worker

Result<> ArmController::request(MotionKind kind, const Eigen::Isometry3d& a, const Eigen::Isometry3d& b, const ForceSpec& force) {
  if (busy() || planning_) {
    say("%s: the arm is busy with another action", to_string(kind));
    return Error{ErrorCode::Refused, msg_.data()};
  }
  if (estopped() || backend_.brakesEngaged()) {
    say("%s: the arm is %s", to_string(kind), estopped() ? "emergency-stopped" : "braked (arm start first)");
    return Error{ErrorCode::Refused, msg_.data()};
  }
  PlanRequest r;
  r.kind = kind;
  r.q = qCmd_;
  r.a = a;
  r.b = b;
  r.force = force;
  r.scale = speed_.scale();
  planHaltReq_.store(false, std::memory_order_release);  // a halt before this request is not one of it
  if (!planWorker_.submit(r)) {
    say("%s: the planner is still finishing a cancelled plan; try again", to_string(kind));
    return Error{ErrorCode::InUse, msg_.data()};
  }
  planning_ = true;
  msg_[0] = '\0';
  return {};
}

Result<> ArmController::requestMove(const Eigen::Isometry3d& target) { return request(MotionKind::Move, target, target, {}); }
Result<> ArmController::requestMovej(const Eigen::Isometry3d& target) { return request(MotionKind::MoveJ, target, target, {}); }
Result<> ArmController::requestCircle(const Eigen::Isometry3d& via, const Eigen::Isometry3d& end) {
  return request(MotionKind::Circle, via, end, {});
}
Result<> ArmController::requestFmove(const ForceSpec& force, const Eigen::Isometry3d& target) {
  return request(MotionKind::FMove, target, target, force);
}
Result<> ArmController::requestApproach(const Eigen::Isometry3d& target) { return request(MotionKind::Approach, target, target, {}); }
Result<> ArmController::requestRetreat(const Eigen::Isometry3d& target) { return request(MotionKind::Retreat, target, target, {}); }

ActionStatus ArmController::pollPlan() {
  if (!planning_) return busy() ? ActionStatus::Running : ActionStatus::Idle;
  const ActionStatus s = planWorker_.poll();
  if (s == ActionStatus::Running) return s;
  planning_ = false;
  if (s != ActionStatus::Succeeded) {
    say("%s: the plan was dropped", to_string(planWorker_.request().kind));
    return ActionStatus::Failed;
  }
  if (!planWorker_.result().ok()) return ActionStatus::Failed;
  if (planHaltReq_.exchange(false, std::memory_order_acq_rel)) {
    say("%s halted before it started", to_string(planWorker_.request().kind));
    return ActionStatus::Failed;
  }
  return load(planWorker_.motion()) ? ActionStatus::Running : ActionStatus::Failed;
}

const char* ArmController::planFailure() const {
  const Result<>& r = planWorker_.result();
  return !planning_ && !r.ok() && msg_[0] == '\0' ? r.error().message.c_str() : msg_.data();
}

void ArmController::cancelPlan() {
  if (!planning_) return;
  planWorker_.cancel();
  planning_ = false;
}

Result<> ArmController::start(const Motion& m) {
  if (!load(m)) return Error{ErrorCode::Refused, msg_.data()};
  return {};
}

Result<> ArmController::startGripper(bool close) {
  if (!loadGripper(close)) return Error{ErrorCode::Refused, msg_.data()};
  gripperAction_ = close ? "close" : "open";
  return {};
}

bool ArmController::load(const Motion& m) {
  if (busy()) {
    say("%s: the arm is busy with another action", to_string(m.kind));
    return false;
  }
  if (estopped() || backend_.brakesEngaged()) {
    say("%s: the arm is %s", to_string(m.kind), estopped() ? "emergency-stopped" : "braked (arm start first)");
    return false;
  }
  const double moved = (m.qStart - qCmd_).cwiseAbs().maxCoeff();
  if (moved > 1e-3) {
    say("%s: planned from a configuration %.4f rad away from the current one; plan again",
        to_string(m.kind), moved);
    return false;
  }
  motion_ = m;
  seg_ = 0;
  t_ = s_ = sdot_ = settleT_ = holdT_ = 0;
  delta_.setZero();
  limitHit_ = 0;
  msg_[0] = '\0';
  result_ = ActionStatus::Running;
  if (m.hasForce) {  // tare the sensor at rest before moving
    tareSum_.setZero();
    tareN_ = 0;
    mode_ = Mode::Tare;
  } else {
    mode_ = Mode::Run;
  }
  beginSegment();
  return true;
}

bool ArmController::loadGripper(bool close) {
  if (busy() || estopped()) {
    say("%s: the arm is %s", close ? "close" : "open", estopped() ? "emergency-stopped" : "busy");
    return false;
  }
  gripper_.command(close);
  mode_ = Mode::Gripper;
  result_ = ActionStatus::Running;
  settleT_ = 0;
  msg_[0] = '\0';
  return true;
}

Result<> ArmController::armStart() {
  if (estopped()) return Error{ErrorCode::Refused, "arm start: emergency stop active (reset it first)"};
  backend_.setBrakes(false);
  return {};
}

Result<> ArmController::armStop() {
  if (busy()) return Error{ErrorCode::Refused, "arm stop: the arm is moving"};
  backend_.setBrakes(true);
  return {};
}

void ArmController::resetEstop() {
  estopReq_.store(false, std::memory_order_release);
  backend_.readJoints(qMeas_);
  qCmd_ = qMeas_;
  mode_ = Mode::Idle;
  result_ = ActionStatus::Idle;
}

// ---------------------------------------------------------------- the control step

void ArmController::beginSegment() {
  anchor_ = qCmd_;  // joint segments start exactly where the command is (no jump)
  t_ = 0;
}

void ArmController::track(double s, double sdot, bool admit) {
  const Segment& sg = motion_.seg[seg_];
  if (sg.kind == SegmentKind::Joint) {
    qCmd_ = anchor_ + s * (sg.q1 - anchor_);
    qdCmd_ = sdot * (sg.q1 - anchor_);
    return;
  }
  const ArmModel& m = planner_.model();
  Eigen::Isometry3d xd, x;
  Vector6 dxds;
  sg.poseAt(s, xd, dxds);
  Vector6 twist = dxds * sdot;
  if (motion_.hasForce) {
    // Admittance on the controlled tool axes: the offset moves with the force error.
    Vector6 rate = Vector6::Zero();
    if (admit) {
      for (int i = 0; i < 6; ++i) {
        if (!motion_.force.controlled(i)) continue;
        const bool lin = i < 3;
        const double r = (lin ? cfg_.admForceGain : cfg_.admTorqueGain) *
                         (wrench_[i] - motion_.force.setpoint[i]);
        const double mx = lin ? cfg_.admMaxLin : cfg_.admMaxAng;
        rate[i] = std::fmax(-mx, std::fmin(mx, r));
      }
    }
    delta_ += rate * cfg_.dt;
    const Eigen::Matrix3d r = xd.linear();
    xd = xd * toolOffset(delta_);
    twist.head<3>() += r * rate.head<3>();
    twist.tail<3>() += r * rate.tail<3>();
  }
  Jacobian j;
  forwardJacobian(m, qCmd_, x, j);
  const Vector6 v = twist + cfg_.trackGain * poseError(x, xd);
  const Eigen::Matrix<double, 6, 6> a = j * j.transpose() + 1e-8 * Eigen::Matrix<double, 6, 6>::Identity();
  qdCmd_ = j.transpose() * a.ldlt().solve(v);
  const double over = qdCmd_.cwiseAbs().cwiseQuotient(m.qdMax).maxCoeff();
  if (over > 1.0) qdCmd_ /= over;  // never command past a joint speed limit
  qCmd_ += qdCmd_ * cfg_.dt;
  if (motion_.hasForce) {
    // The admittance offset leaves the validated path: guard the joint limits at run time.
    const LimitCheck c = jointLimitMargin(m, qCmd_);
    if (c.margin < 0) {
      qCmd_ = qCmd_.cwiseMax(m.qMin).cwiseMin(m.qMax);
      limitHit_ = c.joint + 1;
    }
  }
}

bool ArmController::checkForceLimits() {
  const ForceSpec& f = motion_.force;
  for (int i = 0; i < 6; ++i) {
    if (f.aborts(i) && std::abs(wrench_[i]) > f.limit[i]) {
      say("fmove: force limit hit: |%s| = %.2f %s > %.2f %s at %.0f%% of the path", kAxis[i],
          std::abs(wrench_[i]), i < 3 ? "N" : "Nm", f.limit[i], i < 3 ? "N" : "Nm", 100 * s_);
      return true;
    }
  }
  const double fn = wrench_.head<3>().norm(), tn = wrench_.tail<3>().norm();
  if (f.forceNormLimit > 0 && fn > f.forceNormLimit) {
    say("fmove: force limit hit: |f| = %.2f N > %.2f N at %.0f%% of the path", fn, f.forceNormLimit, 100 * s_);
    return true;
  }
  if (f.torqueNormLimit > 0 && tn > f.torqueNormLimit) {
    say("fmove: torque limit hit: |t| = %.2f Nm > %.2f Nm at %.0f%% of the path", tn, f.torqueNormLimit, 100 * s_);
    return true;
  }
  return false;
}

// A force move must not run blind: a sensor that stopped sending or sends garbage stops it.
bool ArmController::forceSensorFailed() {
  const SensorHealth h = forceTorque_.health();
  if (h == SensorHealth::Ok) return false;
  char detail[160];
  forceTorque_.healthDetail(detail, sizeof detail);
  say("fmove: the force/torque sensor is %s%s%s%s at %.0f%% of the path", healthName(h), detail[0] ? " (" : "", detail, detail[0] ? ")" : "",
      100 * s_);
  return true;
}

void ArmController::beginStop(ActionStatus result) {
  stopResult_ = result;
  if (mode_ == Mode::Run) {
    mode_ = Mode::Stopping;
  } else {
    finish(result);  // already at rest (tare, settle)
  }
}

void ArmController::finish(ActionStatus result) {
  mode_ = Mode::Idle;
  result_ = result;
  qdCmd_.setZero();
}

ActionStatus ArmController::step() {
  const bool ran = busy();
  lastAction_ = mode_ == Mode::Gripper ? gripperAction_ : to_string(motion_.kind);
  backend_.readJoints(qMeas_);
  (void)forceTorque_.read(raw_);  // no new sample: the last one stands (the health check below stops a force move)
  wrench_ += cfg_.forceFilter * ((raw_ - tare_) - wrench_);
  time_ += cfg_.dt;

  if (estopReq_.exchange(false, std::memory_order_acq_rel) && mode_ != Mode::EStopped) {
    // Emergency: zero velocity where the arm is, brakes on, this very period.
    backend_.setBrakes(true);
    qCmd_ = qMeas_;
    qdCmd_.setZero();
    if (busy()) say("emergency stop at %.0f%% of the %s", 100 * s_, to_string(motion_.kind));
    else say("emergency stop");
    mode_ = Mode::EStopped;
    result_ = ActionStatus::Failed;
  }
  if (haltReq_.exchange(false, std::memory_order_acq_rel) &&
      (mode_ == Mode::Run || mode_ == Mode::Tare || mode_ == Mode::Settle)) {
    say("%s halted at %.0f%% of the path", to_string(motion_.kind), 100 * s_);
    beginStop(ActionStatus::Failed);
  }

  if (grasped_ && (mode_ == Mode::Run || mode_ == Mode::Settle) && !gripper_.read().grasped) {
    grasped_ = false;  // the fingers closed on nothing: what they held is gone
    say("%s: what the gripper held slipped out of the gripper (the fingers closed on nothing) at %.0f%% of the path; the arm stopped",
        to_string(motion_.kind), 100 * s_);
    beginStop(ActionStatus::Failed);
  }

  switch (mode_) {
    case Mode::Idle:
    case Mode::EStopped:
      qdCmd_.setZero();
      break;
    case Mode::Gripper: {
      settleT_ += cfg_.dt;
      if (const GripperHealth h = gripper_.health(); h != GripperHealth::Ok) {
        char detail[160];
        gripper_.healthDetail(detail, sizeof detail);
        say("gripper: the gripper is %s%s%s%s", healthName(h), detail[0] ? " (" : "", detail, detail[0] ? ")" : "");
        finish(ActionStatus::Failed);
        break;
      }
      const GripperReading g = gripper_.read();
      if (settleT_ > 2 * cfg_.dt && !g.moving) {
        grasped_ = g.grasped;
        finish(ActionStatus::Succeeded);
      }
      break;
    }
    case Mode::Tare:
      if (forceSensorFailed()) {
        finish(ActionStatus::Failed);
        break;
      }
      tareSum_ += raw_;
      if (++tareN_ >= cfg_.tareSamples) {
        tare_ = tareSum_ / tareN_;
        wrench_.setZero();
        mode_ = Mode::Run;
      }
      break;
    case Mode::Run: {
      const Segment& sg = motion_.seg[seg_];
      t_ += cfg_.dt;
      const bool done = t_ >= sg.profile.duration;
      s_ = done ? 1.0 : sg.profile.pos(t_);
      sdot_ = done ? 0.0 : sg.profile.vel(t_);
      track(s_, sdot_, true);
      if (motion_.hasForce && (forceSensorFailed() || checkForceLimits())) {
        beginStop(ActionStatus::Failed);
        break;
      }
      if (limitHit_ > 0) {
        say("fmove: joint %d reached its limit while yielding to the force", limitHit_);
        beginStop(ActionStatus::Failed);
        break;
      }
      if (motion_.hasForce && delta_.head<3>().norm() > planner_.config().fmoveMaxYield) {
        say("fmove: no contact: the force-controlled axis yielded %.1f mm without reaching the setpoint",
            delta_.head<3>().norm() * 1e3);
        beginStop(ActionStatus::Failed);
        break;
      }
      if (done) {
        if (++seg_ < motion_.count) {
          beginSegment();
        } else {
          --seg_;
          mode_ = Mode::Settle;
          settleT_ = 0;
        }
      }
      break;
    }
    case Mode::Stopping: {
      // Controlled stop on the path: decelerate s with the profile's own deceleration.
      const Segment& sg = motion_.seg[seg_];
      sdot_ = std::fmax(0.0, sdot_ - sg.profile.a * cfg_.dt);
      s_ = std::fmin(1.0, s_ + sdot_ * cfg_.dt);
      track(s_, sdot_, false);
      if (sdot_ <= 0.0) finish(stopResult_);
      break;
    }
    case Mode::Settle: {
      settleT_ += cfg_.dt;
      track(1.0, 0.0, true);
      const ForceSpec& f = motion_.force;
      if (motion_.hasForce && checkForceLimits()) {
        finish(ActionStatus::Failed);
        break;
      }
      if (limitHit_ > 0) {
        say("fmove: joint %d reached its limit while yielding to the force", limitHit_);
        finish(ActionStatus::Failed);
        break;
      }
      if (motion_.hasForce && f.ctrlMask != 0) {
        bool reached = true;
        for (int i = 0; i < 6; ++i)
          if (f.controlled(i) && std::abs(wrench_[i] - f.setpoint[i]) > cfg_.forceTolerance) reached = false;
        holdT_ = reached ? holdT_ + cfg_.dt : 0.0;
        const double yielded = delta_.head<3>().norm();
        if (holdT_ >= cfg_.forceHold) {
          finish(ActionStatus::Succeeded);
        } else if (yielded > planner_.config().fmoveMaxYield) {
          say("fmove: no contact: yielded %.1f mm beyond the target without reaching the setpoint",
              yielded * 1e3);
          finish(ActionStatus::Failed);
        } else if (settleT_ > cfg_.forceTimeout) {
          say("fmove: force setpoint not reached within %.1f s", cfg_.forceTimeout);
          finish(ActionStatus::Failed);
        }
        break;
      }
      const Segment& sg = motion_.seg[seg_];
      bool arrived;
      if (sg.kind == SegmentKind::Joint) {
        arrived = (qMeas_ - sg.q1).cwiseAbs().maxCoeff() < cfg_.settleJoint;
      } else {
        const Vector6 e = poseError(forward(planner_.model(), qMeas_), motion_.xGoal);
        arrived = e.head<3>().norm() < cfg_.settlePos && e.tail<3>().norm() < cfg_.settleRot;
      }
      if (arrived) {
        finish(ActionStatus::Succeeded);
      } else if (settleT_ > cfg_.settleTimeout) {
        say("%s: the arm did not settle at the goal within %.1f s", to_string(motion_.kind), cfg_.settleTimeout);
        finish(ActionStatus::Failed);
      }
      break;
    }
  }
  backend_.commandJoints(qCmd_, qdCmd_);
  backend_.endPeriod(cfg_.dt);
  if (char why[200]; backend_.protectiveStop(why, sizeof why)) onProtectiveStop(why, ran);
  return result_;
}

// The arm stopped on its own in this period: the action that ran (or ended in it) fails with why.
void ArmController::onProtectiveStop(const char* why, bool ran) {
  switch (mode_) {
    case Mode::Run:
    case Mode::Tare:
    case Mode::Settle:
      say("%s: %s; the arm stopped", to_string(motion_.kind), why);
      beginStop(ActionStatus::Failed);
      break;
    case Mode::Gripper:
      say("%s: %s; the arm stopped", gripperAction_, why);
      finish(ActionStatus::Failed);
      break;
    case Mode::Idle:
      if (ran && result_ == ActionStatus::Succeeded) {  // it ended in this very period, on the stop
        say("%s: %s; the arm stopped", lastAction_, why);
        result_ = ActionStatus::Failed;
      }
      break;
    case Mode::Stopping:  // already coming to rest for another reason, which it reports
    case Mode::EStopped:
      break;
  }
}

}  // namespace labseq::arm
