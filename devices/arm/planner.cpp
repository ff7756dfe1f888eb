#include "devices/arm/planner.hpp"

#include "devices/arm/transform.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>

namespace labseq::arm {

namespace {
constexpr double kRadToDeg = 180.0 / std::numbers::pi;

template <typename... A>
Error fail(ErrorCode code, const char* f, A... a) {
  char b[256];
  std::snprintf(b, sizeof b, f, a...);
  return Error{code, b};
}

double pct(double tBefore, double s, double dur, double total) {
  return total > 0 ? 100.0 * (tBefore + s * dur) / total : 100.0 * s;
}
}  // namespace

const char* to_string(MotionKind k) {
  switch (k) {
    case MotionKind::Move: return "move";
    case MotionKind::MoveJ: return "movej";
    case MotionKind::Circle: return "circle";
    case MotionKind::FMove: return "fmove";
    case MotionKind::Approach: return "approach";
    case MotionKind::Retreat: return "retreat";
  }
  return "?";
}

double Motion::duration() const {
  double t = 0;
  for (int i = 0; i < count; ++i) t += seg[i].profile.duration;
  return t;
}

Planner::Planner(const ArmModel& m, PlannerConfig c) : model_(m), ik_(m), cfg_(c) {}

Result<> Planner::timeSegment(Segment& s, double scale, double linSpeed) const {
  if (!(scale > 0) || scale > 1) return fail(ErrorCode::Invalid, "speed scale %g is not in (0, 1]", scale);
  double v = 1e9, a = 1e9;  // path-parameter speed and acceleration (1/s, 1/s^2)
  if (s.kind == SegmentKind::Joint) {
    for (int i = 0; i < kDof; ++i) {
      const double d = std::abs(s.q1[i] - s.q0[i]);
      if (d < 1e-12) continue;
      v = std::min(v, scale * model_.qdMax[i] / d);
      a = std::min(a, scale * model_.qddMax[i] / d);
    }
  } else {
    const double l = s.length(), th = s.turn();
    if (l > 1e-12) {
      v = std::min(v, scale * linSpeed / l);
      a = std::min(a, scale * model_.maxLinAccel / l);
    }
    if (th > 1e-12) {
      v = std::min(v, scale * model_.maxAngSpeed / th);
      a = std::min(a, scale * model_.maxAngAccel / th);
    }
  }
  s.profile = v >= 1e9 ? Trapezoid{} : Trapezoid::make(v, a);  // zero-length: nothing to do
  return {};
}

Result<> Planner::checkJoint(const Segment& s, double tBefore, double tTotal, PlanMargin& m) const {
  // The joint box is convex: a straight joint-space segment is inside iff its ends are.
  for (int end = 0; end < 2; ++end) {
    const Joints& q = end == 0 ? s.q0 : s.q1;
    for (int i = 0; i < kDof; ++i) {
      const double lim = q[i] > model_.qMax[i] ? model_.qMax[i] : model_.qMin[i];
      if (q[i] > model_.qMax[i] || q[i] < model_.qMin[i])
        return fail(ErrorCode::Refused, "joint %d would reach %.3f rad (%.1f deg), limit %.3f rad, at %.0f%% of the path",
                    i + 1, q[i], q[i] * kRadToDeg, lim, pct(tBefore, end, s.profile.duration, tTotal));
    }
    const LimitCheck c = jointLimitMargin(model_, q);
    if (c.margin < m.jointMargin)
      m = {c.margin, c.joint + 1, pct(tBefore, end, s.profile.duration, tTotal) / 100,
           m.minManipulability, m.speedRatio};
  }
  for (int i = 0; i < kDof; ++i)
    m.speedRatio = std::max(m.speedRatio, s.profile.v * std::abs(s.q1[i] - s.q0[i]) / model_.qdMax[i]);
  return {};
}

Result<> Planner::checkCartesian(Segment& s, Joints& q, double tBefore, double tTotal,
                                  PlanMargin& m) const {
  const double dur = s.profile.duration;
  const int n = std::clamp(static_cast<int>(std::ceil(std::max(s.length() / cfg_.sampleStepM,
                                                               s.turn() / cfg_.sampleStepRad))),
                           cfg_.minSamples, cfg_.maxSamples);
  s.q0 = q;
  Eigen::Isometry3d x, fk;
  Vector6 dx;
  Jacobian j;
  Joints qPrev = q;
  // The whole path is walked before judging, so that a refusal reports the worst point
  // (the largest excursion past a limit, the highest joint speed), not merely the first.
  int overJoint = -1, fastJoint = -1;
  double overBy = 0, overQ = 0, overAt = 0, fastRatio = 1.0, fastQd = 0, fastAt = 0;
  for (int k = 0; k <= n; ++k) {
    const double sk = static_cast<double>(k) / n;
    s.poseAt(sk, x, dx);
    bool converged = false;
    Vector6 e;
    for (int it = 0; it < 12; ++it) {
      forwardJacobian(model_, q, fk, j);
      e = poseError(fk, x);
      if (e.head<3>().norm() < 1e-9 && e.tail<3>().norm() < 1e-9) {
        converged = true;
        break;
      }
      const Eigen::Matrix<double, 6, 6> a = j * j.transpose() + 1e-10 * Eigen::Matrix<double, 6, 6>::Identity();
      q += j.transpose() * a.ldlt().solve(e);
    }
    const double w = manipulability(j);
    const double at = pct(tBefore, sk, dur, tTotal);
    // Reach and singularities end the walk: beyond them the joint path is not defined.
    if (w < model_.minManipulability)
      return fail(ErrorCode::Refused, "the path passes through a singularity (manipulability %.4f, threshold %.4f) at %.0f%% of the path",
                  w, model_.minManipulability, at);
    if (!converged)
      return fail(ErrorCode::Refused, "the pose at %.0f%% of the path is out of reach (%.1f mm, %.2f deg away)", at,
                  e.head<3>().norm() * 1e3, e.tail<3>().norm() * kRadToDeg);
    for (int i = 0; i < kDof; ++i) {
      const double by = std::max(q[i] - model_.qMax[i], model_.qMin[i] - q[i]);
      if (by > overBy) {
        overBy = by;
        overJoint = i;
        overQ = q[i];
        overAt = at;
      }
    }
    if (k > 0) {
      // Joint speed at the top path speed of the profile (conservative: the peak everywhere).
      for (int i = 0; i < kDof; ++i) {
        const double qd = std::abs(q[i] - qPrev[i]) * n * s.profile.v;
        const double r = qd / model_.qdMax[i];
        if (r > fastRatio + 1e-9) {
          fastRatio = r;
          fastJoint = i;
          fastQd = qd;
          fastAt = at;
        }
        m.speedRatio = std::max(m.speedRatio, r);
      }
    }
    const LimitCheck c = jointLimitMargin(model_, q);
    if (c.margin < m.jointMargin) {
      m.jointMargin = c.margin;
      m.joint = c.joint + 1;
      m.jointAt = at / 100;
    }
    m.minManipulability = std::min(m.minManipulability, w);
    qPrev = q;
  }
  if (overJoint >= 0) {
    const double lim = overQ > 0 ? model_.qMax[overJoint] : model_.qMin[overJoint];
    return fail(ErrorCode::Refused, "joint %d would reach %.3f rad (%.1f deg), limit %.3f rad, at %.0f%% of the path",
                overJoint + 1, overQ, overQ * kRadToDeg, lim, overAt);
  }
  if (fastJoint >= 0)
    return fail(ErrorCode::Refused, "joint %d would need %.2f rad/s, limit %.2f rad/s, at %.0f%% of the path "
                "(lower the speed with pushspeed)", fastJoint + 1, fastQd, model_.qdMax[fastJoint], fastAt);
  s.q1 = q;
  return {};
}

Result<> Planner::finish(Motion& out, double scale) const {
  const double lin = out.kind == MotionKind::FMove ? cfg_.fmoveLinSpeed : model_.maxLinSpeed;
  Joints q = out.qStart;
  double total = 0;
  for (int i = 0; i < out.count; ++i) {
    Segment& s = out.seg[i];
    if (s.kind == SegmentKind::Joint) s.q0 = q;
    if (Result<> st = timeSegment(s, scale, lin); !st.ok()) return st;
    total += s.profile.duration;
    q = s.q1;  // for a Cartesian segment the caller's estimate; the check below sets the real one
  }
  out.margin = PlanMargin{1e300, 0, 0, 1e300, 0};
  q = out.qStart;
  double t = 0;
  for (int i = 0; i < out.count; ++i) {
    Segment& s = out.seg[i];
    if (s.cartesian()) {
      if (Result<> st = checkCartesian(s, q, t, total, out.margin); !st.ok()) return st;
    } else {
      s.q0 = q;
      if (Result<> st = checkJoint(s, t, total, out.margin); !st.ok()) return st;
      q = s.q1;
    }
    t += s.profile.duration;
  }
  if (out.margin.minManipulability > 1e299) out.margin.minManipulability = 0;  // joint-only
  out.qGoal = q;
  const Segment& last = out.seg[out.count - 1];
  out.xGoal = last.cartesian() ? last.x1 : forward(model_, q);
  return {};
}

Result<> Planner::planMove(const Joints& q, const Eigen::Isometry3d& target, double scale,
                            Motion& out) const {
  out = Motion{};
  out.kind = MotionKind::Move;
  out.qStart = q;
  out.seg[0] = Segment::line(forward(model_, q), target);
  out.count = 1;
  Result<> st = finish(out, scale);
  return st.ok() ? st : Error{st.error().code, "move: " + st.error().message};
}

Result<> Planner::planMovej(const Joints& q, const Joints& goal, double scale, Motion& out) const {
  out = Motion{};
  out.kind = MotionKind::MoveJ;
  out.qStart = q;
  out.seg[0] = Segment::joint(q, goal);
  out.count = 1;
  Result<> st = finish(out, scale);
  return st.ok() ? st : Error{st.error().code, "movej: " + st.error().message};
}

Result<> Planner::planMovej(const Joints& q, const Eigen::Isometry3d& target, double scale,
                             Motion& out) const {
  Joints goal;
  const IkResult r = ik_.solve(target, q, goal);
  if (!r.ok)
    return fail(ErrorCode::Refused, "movej: the target is out of reach within the joint limits (closest %.1f mm, %.2f deg away)",
                r.posErr * 1e3, r.rotErr * kRadToDeg);
  return planMovej(q, goal, scale, out);
}

Result<> Planner::planCircle(const Joints& q, const Eigen::Isometry3d& via,
                              const Eigen::Isometry3d& end, double scale, Motion& out) const {
  out = Motion{};
  out.kind = MotionKind::Circle;
  out.qStart = q;
  if (!Segment::arc(forward(model_, q), via, end, out.seg[0]))
    return Error{ErrorCode::Invalid, "circle: the current position, the via point and the end point are collinear"};
  out.count = 1;
  Result<> st = finish(out, scale);
  return st.ok() ? st : Error{st.error().code, "circle: " + st.error().message};
}

Result<> Planner::planFmove(const Joints& q, const ForceSpec& f, const Eigen::Isometry3d& target,
                             double scale, Motion& out) const {
  if (f.ctrlMask == 0 && f.abortMask == 0 && f.forceNormLimit <= 0 && f.torqueNormLimit <= 0)
    return Error{ErrorCode::Invalid, "fmove: neither a CTRL nor an ABORT condition given"};
  for (int i = 0; i < 6; ++i)
    if (f.aborts(i) && !(f.limit[i] > 0)) return fail(ErrorCode::Invalid, "fmove: ABORT limit of axis %d must be > 0", i + 1);
  out = Motion{};
  out.kind = MotionKind::FMove;
  out.qStart = q;
  out.hasForce = true;
  out.force = f;
  out.seg[0] = Segment::line(forward(model_, q), target);
  out.count = 1;
  if (Result<> st = finish(out, scale); !st.ok()) return Error{st.error().code, "fmove: " + st.error().message};
  // A force-controlled translation may yield past the line's end: that region must be reachable.
  for (int i = 0; i < 3; ++i) {
    if (!f.controlled(i)) continue;
    Eigen::Isometry3d shifted = target;
    const double dir = f.setpoint[i] < 0 ? 1.0 : -1.0;  // towards the contact it seeks
    shifted.translation() += target.linear().col(i) * dir * cfg_.fmoveMaxYield;
    Joints qs;
    if (!ik_.solve(shifted, out.qGoal, qs).ok)
      return fail(ErrorCode::Refused, "fmove: the force-controlled axis %c may yield up to %.0f mm beyond the target, "
                  "which is out of reach within the joint limits", "xyz"[i], cfg_.fmoveMaxYield * 1e3);
  }
  return {};
}

Result<> Planner::planApproach(const Joints& q, const Eigen::Isometry3d& target, double scale,
                                Motion& out) const {
  const Joints away = (q - model_.park).cwiseAbs();
  int worst = 0;
  away.maxCoeff(&worst);
  if (away[worst] > cfg_.parkTolerance)
    return fail(ErrorCode::Refused, "approach: the arm must start from its park configuration (joint %d is %.3f rad away)",
                worst + 1, away[worst]);
  Joints best;
  if (!ik_.solveBestScope(target, q, best))
    return Error{ErrorCode::Refused, "approach: the target is out of reach within the joint limits"};
  out = Motion{};
  out.kind = MotionKind::Approach;
  out.qStart = q;
  Joints turned = q;
  turned[0] = best[0];  // unfold in order: turn the base towards the target first
  out.seg[0] = Segment::joint(q, turned);
  out.seg[1] = Segment::joint(turned, best);
  out.count = 2;
  Result<> st = finish(out, scale);
  return st.ok() ? st : Error{st.error().code, "approach: " + st.error().message};
}

Result<> Planner::planRetreat(const Joints& q, const Eigen::Isometry3d& target, double scale,
                               Motion& out) const {
  // Validate the straight line first: the joint moves back to park start where it ends.
  Motion line;
  if (Result<> st = planMove(q, target, scale, line); !st.ok())
    return Error{st.error().code, "retreat: " + st.error().message.substr(6)};
  out = Motion{};
  out.kind = MotionKind::Retreat;
  out.qStart = q;
  out.seg[0] = line.seg[0];
  Joints turned = model_.park;
  turned[0] = line.qGoal[0];
  out.seg[1] = Segment::joint(line.qGoal, turned);
  out.seg[2] = Segment::joint(turned, model_.park);
  out.count = 3;
  Result<> st = finish(out, scale);
  return st.ok() ? st : Error{st.error().code, "retreat: " + st.error().message};
}

}  // namespace labseq::arm
