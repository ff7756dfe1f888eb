#include "test/devices/arm/rig.hpp"

#include <doctest/doctest.h>

#include <cstdio>
#include <string>

using namespace labseq;
using namespace labseq::arm;
using labseq::ActionStatus;
using labseq::Result;
using labseq::arm::test::Rig;

namespace {
// A table 30 mm below the TCP (tool points down in the working configuration).
void addTable(Rig& r, double below = 0.03) {
  const Eigen::Vector3d p = r.arm.tcp().translation() - Eigen::Vector3d(0, 0, below);
  r.world.addPlane(p, Eigen::Vector3d::UnitZ(), 5000.0);
}
}  // namespace

TEST_CASE("working configuration points the tool down") {
  Rig r;
  CHECK(r.arm.tcp().linear().col(2).z() < -0.99);
}

TEST_CASE("fmove with CTRL fz holds the force setpoint on a surface") {
  Rig r;
  addTable(r);
  ForceSpec f;
  f.control(kFz, -5.0);        // press with 5 N
  f.abortAt(kFz, 15.0);
  f.forceNormLimit = 30.0;
  // Target 10 mm above the table: the force-controlled z yields on until 5 N are reached.
  REQUIRE(r.arm.startFmove(f, r.shifted({0.02, 0, -0.02})).ok());
  CHECK(r.run() == ActionStatus::Succeeded);
  MESSAGE("contact force " << r.sim.trueWrench()[2] << " N (tool z), measured " << r.arm.wrench()[2]);
  CHECK(r.sim.trueWrench()[2] == doctest::Approx(-5.0).epsilon(0.15));
  // The x motion of the line was still carried out.
  CHECK(r.arm.tcp().translation().x() == doctest::Approx(r.arm.motion().xGoal.translation().x()).epsilon(1e-3));
}

TEST_CASE("fmove guarded by ABORT stops on contact and reports the force") {
  Rig r;
  addTable(r);
  ForceSpec f;
  f.abortAt(kFz, 3.0);
  REQUIRE(r.arm.startFmove(f, r.shifted({0, 0, -0.06})).ok());  // 30 mm into the table
  CHECK(r.run() == ActionStatus::Failed);
  const std::string msg = r.arm.message();
  MESSAGE(msg);
  CHECK(msg.find("force limit hit: |fz|") != std::string::npos);
  // Controlled stop: shortly after the limit, not pushed through the table.
  const double depth = r.world.planes[0].point.z() - r.arm.tcp().translation().z();
  CHECK(depth < 0.003);
  CHECK_FALSE(r.arm.busy());
  // It holds still afterwards.
  const Joints q = r.arm.commanded();
  for (int i = 0; i < 100; ++i) r.arm.step();
  CHECK((r.arm.commanded() - q).norm() == 0.0);
  CHECK((r.arm.joints() - q).norm() < 1e-6);
}

TEST_CASE("fmove force limit below the setpoint fails with the measured force") {
  Rig r;
  addTable(r);
  ForceSpec f;
  f.control(kFz, -8.0);
  f.forceNormLimit = 4.0;
  REQUIRE(r.arm.startFmove(f, r.shifted({0, 0, -0.02})).ok());
  CHECK(r.run() == ActionStatus::Failed);
  const std::string msg = r.arm.message();
  MESSAGE(msg);
  CHECK(msg.find("|f| = 4.") != std::string::npos);
}

TEST_CASE("fmove without anything to touch fails after the allowed yield") {
  Rig r;
  ForceSpec f;
  f.control(kFz, -5.0);
  REQUIRE(r.arm.startFmove(f, r.shifted({0, 0, -0.01})).ok());
  CHECK(r.run() == ActionStatus::Failed);
  MESSAGE(std::string(r.arm.message()));
  CHECK(std::string(r.arm.message()).find("setpoint") != std::string::npos);
}

TEST_CASE("fmove tares the sensor (bias and drift do not count as contact)") {
  labseq::arm::SimConfig sc;
  sc.ftsBias = 4.0;  // would trip the 3 N limit at once without a tare
  Rig r(labseq::arm::test::workQ(), sc);
  ForceSpec f;
  f.abortAt(kFz, 3.0);
  REQUIRE(r.arm.startFmove(f, r.shifted({0, 0, -0.02})).ok());
  CHECK(r.run() == ActionStatus::Succeeded);
}

TEST_CASE("the tare handles the sensor's bias, drift and noise on forces and torques") {
  labseq::arm::SimConfig sc;
  sc.ftsBias = 6.0;          // N on every force axis
  sc.ftsTorqueBias = 0.8;    // Nm on every torque axis
  sc.ftsDrift = 0.05;        // N/s
  sc.ftsTorqueDrift = 0.005; // Nm/s
  sc.ftsNoise = 0.2;         // N (0.02 Nm)
  sc.seed = 7;
  Rig r(labseq::arm::test::workQ(), sc);
  // Let the bias drift away from its start for 20 s before the move (the arm holds still).
  for (int i = 0; i < 20000; ++i) r.arm.step();
  addTable(r);
  ForceSpec f;
  f.control(kFz, -5.0);
  f.abortAt(kFz, 15.0);
  f.torqueNormLimit = 0.5;  // the torque bias alone (1.4 Nm in norm) would trip it without a tare
  REQUIRE(r.arm.startFmove(f, r.shifted({0.02, 0, -0.02})).ok());
  CHECK(r.run() == ActionStatus::Succeeded);
  MESSAGE("bias " << r.sim.forceTorque().bias().transpose() << "; contact " << r.sim.trueWrench()[2] << " N");
  CHECK(r.sim.forceTorque().bias()[2] > 6.9);  // it did drift (6 N + 20 s x 0.05 N/s)
  CHECK(r.sim.trueWrench()[2] == doctest::Approx(-5.0).epsilon(0.15));
}

namespace {
// A sensor that stops sending after a number of samples, as a cut cable would.
struct FailingSensor final : labseq::arm::ForceTorqueSensor {
  int samples;
  explicit FailingSensor(int n) : samples(n) {}
  bool read(Vector6& w) override {
    w.setZero();
    return samples-- > 0;
  }
  SensorHealth health() const override { return samples > 0 ? SensorHealth::Ok : SensorHealth::Silent; }
  void healthDetail(char* out, std::size_t size) const override { std::snprintf(out, size, "no RDT record for 0.25 s from 192.0.2.7"); }
};
}  // namespace

TEST_CASE("fmove stops when the force/torque sensor falls silent, and says so") {
  Rig r;
  FailingSensor silent(200);  // tare (20 samples) passes, then the line runs blind
  ArmController arm(r.sim, silent, r.sim.gripper(), r.model);
  REQUIRE(arm.armStart().ok());
  ForceSpec f;
  f.abortAt(kFz, 3.0);
  Eigen::Isometry3d target = arm.tcp();
  target.translation().z() -= 0.05;
  REQUIRE(arm.startFmove(f, target).ok());
  ActionStatus st = ActionStatus::Running;
  for (int i = 0; i < 30000 && st == ActionStatus::Running; ++i) st = arm.step();
  CHECK(st == ActionStatus::Failed);
  CHECK(std::string(arm.message()).find("force/torque sensor is silent") != std::string::npos);
  // The sensor's own words, as a driver gives them.
  CHECK(std::string(arm.message()).find("(no RDT record for 0.25 s from 192.0.2.7)") != std::string::npos);
  CHECK_FALSE(arm.busy());
}

TEST_CASE("fmove refuses an empty spec") {
  Rig r;
  CHECK(r.arm.startFmove(ForceSpec{}, r.shifted({0, 0, -0.01})).error().message.find("neither") != std::string::npos);
}

TEST_CASE("fmove: a joint limit reached while yielding stops the motion") {
  Joints q;
  q << 0, 1.52, 0, 1.0, 0, 0.62, 0;  // shoulder leaning far forward, 4 deg from its limit
  Rig r(q);
  ForceSpec f;
  f.control(kFz, -10.0);  // yield down along tool z: leans the shoulder further; nothing to touch
  // The default planner refuses this (the yield region is out of reach); plan with a planner that
  // only checks 1 mm of yield to exercise the run-time guard behind that check.
  const Result<> refused = r.arm.startFmove(f, r.arm.tcp());
  MESSAGE(refused.error().message);
  CHECK(refused.error().message.find("yield") != std::string::npos);
  PlannerConfig pc;
  pc.fmoveMaxYield = 0.001;
  Motion m;
  REQUIRE(Planner(r.model, pc).planFmove(r.arm.commanded(), f, r.arm.tcp(), 1.0, m).ok());
  REQUIRE(r.arm.start(m).ok());
  CHECK(r.run() == ActionStatus::Failed);
  const std::string msg = r.arm.message();
  MESSAGE(msg);
  CHECK(msg.find("joint 2 reached its limit") != std::string::npos);
  CHECK(jointLimitMargin(r.model, r.arm.commanded()).margin >= 0);
}
