#include "devices/arm/pa10_model.hpp"

#include <numbers>

namespace labseq::arm {

namespace {
constexpr double deg(double d) { return d * std::numbers::pi / 180.0; }
}  // namespace

// Sources:
//  * Geometry: Mitsubishi Heavy Industries "PA10 Portable General Purpose Intelligent Arm"
//    spec sheet (PA10-7C): base to shoulder 317 mm, shoulder to elbow 450 mm, elbow to wrist
//    480 mm, wrist to flange 70 mm; an S-R-S arm (spherical shoulder S1-S2-S3, elbow E1,
//    spherical wrist E2-W1-W2). The DH table below is the one widely used in the literature
//    for that geometry (all a_i = 0, alpha alternating -90/+90 deg).
//  * Joint ranges (spec sheet): S1 +-177, S2 +-94, S3 +-174, E1 +-137, E2 +-255, W1 +-165,
//    W2 +-255 deg. We use S2 +-91 deg, the smaller of the two figures found in published
//    PA-10 descriptions, to stay conservative.
//  * Joint speeds (spec sheet): S1, S2 57 deg/s; S3, E1 114 deg/s; E2, W1, W2 360 deg/s.
//  * NOT published: joint accelerations, Cartesian limits, singularity threshold, tool and park
//    configuration. Chosen conservatively here: every joint may reach its top speed in 0.5 s;
//    TCP 0.25 m/s and 45 deg/s, reached in 0.5 s; manipulability >= 0.005 (the straight-up
//    configuration has 0, a typical working pose about 0.05-0.1).
//  These figures have not been checked against the original manual; verify before using them
//  on the real arm.
ArmModel pa10Model() {
  ArmModel m;
  const double h = std::numbers::pi / 2;
  m.dh = {{{0, -h, 0.317, 0},
           {0, h, 0, 0},
           {0, -h, 0.450, 0},
           {0, h, 0, 0},
           {0, -h, 0.480, 0},
           {0, h, 0, 0},
           {0, 0, 0.070, 0}}};
  m.qMax << deg(177), deg(91), deg(174), deg(137), deg(255), deg(165), deg(255);
  m.qMin = -m.qMax;
  m.qdMax << deg(57), deg(57), deg(114), deg(114), deg(360), deg(360), deg(360);
  m.qddMax = m.qdMax / 0.5;
  // Lab tool: FTS plus parallel gripper, fingertip centre 150 mm beyond the flange (assumed).
  m.tool = Eigen::Isometry3d::Identity();
  m.tool.translation() = Eigen::Vector3d(0, 0, 0.150);
  // Folded, elbow up, tool pointing down, away from every joint limit and from singularities.
  m.park << 0, deg(-30), 0, deg(120), 0, deg(60), 0;
  m.maxLinSpeed = 0.25;
  m.maxAngSpeed = deg(45);
  m.maxLinAccel = 0.5;
  m.maxAngAccel = deg(90);
  m.minManipulability = 0.005;
  return m;
}

}  // namespace labseq::arm
