#include "arm/controller.hpp"

#include "arm/transform.hpp"

#include <cmath>
#include <cstdio>

namespace labseq::arm {

namespace {
Eigen::Isometry3d tool_offset(const Vector6& d) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.translation() = d.head<3>();
  const double a = d.tail<3>().norm();
  if (a > 1e-12) t.linear() = Eigen::AngleAxisd(a, d.tail<3>() / a).toRotationMatrix();
  return t;
}
const char* kAxis[6] = {"fx", "fy", "fz", "tx", "ty", "tz"};
}  // namespace

ArmController::ArmController(ArmBackend& backend, const ArmModel& model, ControllerConfig cfg)
    : backend_(backend), planner_(model), cfg_(cfg) {
  backend_.read_joints(q_meas_);
  q_cmd_ = q_meas_;
  anchor_ = q_meas_;
  qd_cmd_.setZero();
}

template <typename... A>
void ArmController::say(const char* fmt, A... a) {
  std::snprintf(msg_.data(), msg_.size(), fmt, a...);
}

Eigen::Isometry3d ArmController::tcp() const { return forward(planner_.model(), q_meas_); }

// ---------------------------------------------------------------- starting actions

Status ArmController::planned(const Status& st) {
  if (!st.ok()) return st;
  return start(scratch_);
}

Status ArmController::start_move(const Eigen::Isometry3d& target) {
  return planned(planner_.plan_move(q_cmd_, target, speed_.scale(), scratch_));
}
Status ArmController::start_movej(const Eigen::Isometry3d& target) {
  return planned(planner_.plan_movej(q_cmd_, target, speed_.scale(), scratch_));
}
Status ArmController::start_movej(const Joints& goal) {
  return planned(planner_.plan_movej(q_cmd_, goal, speed_.scale(), scratch_));
}
Status ArmController::start_circle(const Eigen::Isometry3d& via, const Eigen::Isometry3d& end) {
  return planned(planner_.plan_circle(q_cmd_, via, end, speed_.scale(), scratch_));
}
Status ArmController::start_fmove(const ForceSpec& force, const Eigen::Isometry3d& target) {
  return planned(planner_.plan_fmove(q_cmd_, force, target, speed_.scale(), scratch_));
}
Status ArmController::start_approach(const Eigen::Isometry3d& target) {
  return planned(planner_.plan_approach(q_cmd_, target, speed_.scale(), scratch_));
}
Status ArmController::start_retreat(const Eigen::Isometry3d& target) {
  return planned(planner_.plan_retreat(q_cmd_, target, speed_.scale(), scratch_));
}

Status ArmController::start(const Motion& m) {
  return load(m) ? Status::Ok() : Status::Fail(msg_.data());
}

Status ArmController::start_gripper(bool close) {
  return load_gripper(close) ? Status::Ok() : Status::Fail(msg_.data());
}

bool ArmController::load(const Motion& m) {
  if (busy()) {
    say("%s: the arm is busy with another action", to_string(m.kind));
    return false;
  }
  if (estopped() || backend_.brakes_engaged()) {
    say("%s: the arm is %s", to_string(m.kind), estopped() ? "emergency-stopped" : "braked (arm start first)");
    return false;
  }
  const double moved = (m.q_start - q_cmd_).cwiseAbs().maxCoeff();
  if (moved > 1e-3) {
    say("%s: planned from a configuration %.4f rad away from the current one; plan again",
        to_string(m.kind), moved);
    return false;
  }
  motion_ = m;
  seg_ = 0;
  t_ = s_ = sdot_ = settle_t_ = hold_t_ = 0;
  delta_.setZero();
  limit_hit_ = 0;
  msg_[0] = '\0';
  result_ = ActionState::Running;
  if (m.has_force) {  // tare the sensor at rest before moving
    tare_sum_.setZero();
    tare_n_ = 0;
    mode_ = Mode::Tare;
  } else {
    mode_ = Mode::Run;
  }
  begin_segment();
  return true;
}

bool ArmController::load_gripper(bool close) {
  if (busy() || estopped()) {
    say("%s: the arm is %s", close ? "close" : "open", estopped() ? "emergency-stopped" : "busy");
    return false;
  }
  backend_.command_gripper(close);
  mode_ = Mode::Gripper;
  result_ = ActionState::Running;
  settle_t_ = 0;
  msg_[0] = '\0';
  return true;
}

Status ArmController::arm_start() {
  if (estopped()) return Status::Fail("arm start: emergency stop active (reset it first)");
  backend_.set_brakes(false);
  return Status::Ok();
}

Status ArmController::arm_stop() {
  if (busy()) return Status::Fail("arm stop: the arm is moving");
  backend_.set_brakes(true);
  return Status::Ok();
}

void ArmController::reset_estop() {
  estop_req_.store(false, std::memory_order_release);
  backend_.read_joints(q_meas_);
  q_cmd_ = q_meas_;
  mode_ = Mode::Idle;
  result_ = ActionState::Idle;
}

// ---------------------------------------------------------------- the control step

void ArmController::begin_segment() {
  anchor_ = q_cmd_;  // joint segments start exactly where the command is (no jump)
  t_ = 0;
}

void ArmController::track(double s, double sdot, bool admit) {
  const Segment& sg = motion_.seg[seg_];
  if (sg.kind == SegmentKind::Joint) {
    q_cmd_ = anchor_ + s * (sg.q1 - anchor_);
    qd_cmd_ = sdot * (sg.q1 - anchor_);
    return;
  }
  const ArmModel& m = planner_.model();
  Eigen::Isometry3d xd, x;
  Vector6 dxds;
  sg.pose_at(s, xd, dxds);
  Vector6 twist = dxds * sdot;
  if (motion_.has_force) {
    // Admittance on the controlled tool axes: the offset moves with the force error.
    Vector6 rate = Vector6::Zero();
    if (admit) {
      for (int i = 0; i < 6; ++i) {
        if (!motion_.force.controlled(i)) continue;
        const bool lin = i < 3;
        const double r = (lin ? cfg_.adm_force_gain : cfg_.adm_torque_gain) *
                         (wrench_[i] - motion_.force.setpoint[i]);
        const double mx = lin ? cfg_.adm_max_lin : cfg_.adm_max_ang;
        rate[i] = std::fmax(-mx, std::fmin(mx, r));
      }
    }
    delta_ += rate * cfg_.dt;
    const Eigen::Matrix3d r = xd.linear();
    xd = xd * tool_offset(delta_);
    twist.head<3>() += r * rate.head<3>();
    twist.tail<3>() += r * rate.tail<3>();
  }
  Jacobian j;
  forward_jacobian(m, q_cmd_, x, j);
  const Vector6 v = twist + cfg_.track_gain * pose_error(x, xd);
  const Eigen::Matrix<double, 6, 6> a = j * j.transpose() + 1e-8 * Eigen::Matrix<double, 6, 6>::Identity();
  qd_cmd_ = j.transpose() * a.ldlt().solve(v);
  const double over = qd_cmd_.cwiseAbs().cwiseQuotient(m.qd_max).maxCoeff();
  if (over > 1.0) qd_cmd_ /= over;  // never command past a joint speed limit
  q_cmd_ += qd_cmd_ * cfg_.dt;
  if (motion_.has_force) {
    // The admittance offset leaves the validated path: guard the joint limits at run time.
    const LimitCheck c = joint_limit_margin(m, q_cmd_);
    if (c.margin < 0) {
      q_cmd_ = q_cmd_.cwiseMax(m.q_min).cwiseMin(m.q_max);
      limit_hit_ = c.joint + 1;
    }
  }
}

bool ArmController::check_force_limits() {
  const ForceSpec& f = motion_.force;
  for (int i = 0; i < 6; ++i) {
    if (f.aborts(i) && std::abs(wrench_[i]) > f.limit[i]) {
      say("fmove: force limit hit: |%s| = %.2f %s > %.2f %s at %.0f%% of the path", kAxis[i],
          std::abs(wrench_[i]), i < 3 ? "N" : "Nm", f.limit[i], i < 3 ? "N" : "Nm", 100 * s_);
      return true;
    }
  }
  const double fn = wrench_.head<3>().norm(), tn = wrench_.tail<3>().norm();
  if (f.force_norm_limit > 0 && fn > f.force_norm_limit) {
    say("fmove: force limit hit: |f| = %.2f N > %.2f N at %.0f%% of the path", fn, f.force_norm_limit, 100 * s_);
    return true;
  }
  if (f.torque_norm_limit > 0 && tn > f.torque_norm_limit) {
    say("fmove: torque limit hit: |t| = %.2f Nm > %.2f Nm at %.0f%% of the path", tn, f.torque_norm_limit, 100 * s_);
    return true;
  }
  return false;
}

void ArmController::begin_stop(ActionState result) {
  stop_result_ = result;
  if (mode_ == Mode::Run) {
    mode_ = Mode::Stopping;
  } else {
    finish(result);  // already at rest (tare, settle)
  }
}

void ArmController::finish(ActionState result) {
  mode_ = Mode::Idle;
  result_ = result;
  qd_cmd_.setZero();
}

ActionState ArmController::step() {
  backend_.read_joints(q_meas_);
  backend_.read_wrench(raw_);
  wrench_ += cfg_.force_filter * ((raw_ - tare_) - wrench_);
  time_ += cfg_.dt;

  if (estop_req_.exchange(false, std::memory_order_acq_rel) && mode_ != Mode::EStopped) {
    // Emergency: zero velocity where the arm is, brakes on, this very period.
    backend_.set_brakes(true);
    q_cmd_ = q_meas_;
    qd_cmd_.setZero();
    if (busy()) say("emergency stop at %.0f%% of the %s", 100 * s_, to_string(motion_.kind));
    else say("emergency stop");
    mode_ = Mode::EStopped;
    result_ = ActionState::Failed;
  }
  if (halt_req_.exchange(false, std::memory_order_acq_rel) &&
      (mode_ == Mode::Run || mode_ == Mode::Tare || mode_ == Mode::Settle)) {
    say("%s halted at %.0f%% of the path", to_string(motion_.kind), 100 * s_);
    begin_stop(ActionState::Failed);
  }

  switch (mode_) {
    case Mode::Idle:
    case Mode::EStopped:
      qd_cmd_.setZero();
      break;
    case Mode::Gripper: {
      settle_t_ += cfg_.dt;
      const GripperState g = backend_.read_gripper();
      if (settle_t_ > 2 * cfg_.dt && !g.moving) {
        grasped_ = g.grasped;
        finish(ActionState::Succeeded);
      }
      break;
    }
    case Mode::Tare:
      tare_sum_ += raw_;
      if (++tare_n_ >= cfg_.tare_samples) {
        tare_ = tare_sum_ / tare_n_;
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
      if (motion_.has_force && check_force_limits()) {
        begin_stop(ActionState::Failed);
        break;
      }
      if (limit_hit_ > 0) {
        say("fmove: joint %d reached its limit while yielding to the force", limit_hit_);
        begin_stop(ActionState::Failed);
        break;
      }
      if (motion_.has_force && delta_.head<3>().norm() > planner_.config().fmove_max_yield) {
        say("fmove: no contact: the force-controlled axis yielded %.1f mm without reaching the setpoint",
            delta_.head<3>().norm() * 1e3);
        begin_stop(ActionState::Failed);
        break;
      }
      if (done) {
        if (++seg_ < motion_.count) {
          begin_segment();
        } else {
          --seg_;
          mode_ = Mode::Settle;
          settle_t_ = 0;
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
      if (sdot_ <= 0.0) finish(stop_result_);
      break;
    }
    case Mode::Settle: {
      settle_t_ += cfg_.dt;
      track(1.0, 0.0, true);
      const ForceSpec& f = motion_.force;
      if (motion_.has_force && check_force_limits()) {
        finish(ActionState::Failed);
        break;
      }
      if (limit_hit_ > 0) {
        say("fmove: joint %d reached its limit while yielding to the force", limit_hit_);
        finish(ActionState::Failed);
        break;
      }
      if (motion_.has_force && f.ctrl_mask != 0) {
        bool reached = true;
        for (int i = 0; i < 6; ++i)
          if (f.controlled(i) && std::abs(wrench_[i] - f.setpoint[i]) > cfg_.force_tolerance) reached = false;
        hold_t_ = reached ? hold_t_ + cfg_.dt : 0.0;
        const double yielded = delta_.head<3>().norm();
        if (hold_t_ >= cfg_.force_hold) {
          finish(ActionState::Succeeded);
        } else if (yielded > planner_.config().fmove_max_yield) {
          say("fmove: no contact: yielded %.1f mm beyond the target without reaching the setpoint",
              yielded * 1e3);
          finish(ActionState::Failed);
        } else if (settle_t_ > cfg_.force_timeout) {
          say("fmove: force setpoint not reached within %.1f s", cfg_.force_timeout);
          finish(ActionState::Failed);
        }
        break;
      }
      const Segment& sg = motion_.seg[seg_];
      bool arrived;
      if (sg.kind == SegmentKind::Joint) {
        arrived = (q_meas_ - sg.q1).cwiseAbs().maxCoeff() < cfg_.settle_joint;
      } else {
        const Vector6 e = pose_error(forward(planner_.model(), q_meas_), motion_.x_goal);
        arrived = e.head<3>().norm() < cfg_.settle_pos && e.tail<3>().norm() < cfg_.settle_rot;
      }
      if (arrived) {
        finish(ActionState::Succeeded);
      } else if (settle_t_ > cfg_.settle_timeout) {
        say("%s: the arm did not settle at the goal within %.1f s", to_string(motion_.kind), cfg_.settle_timeout);
        finish(ActionState::Failed);
      }
      break;
    }
  }
  backend_.command_joints(q_cmd_, qd_cmd_);
  backend_.end_period(cfg_.dt);
  return result_;
}

}  // namespace labseq::arm
