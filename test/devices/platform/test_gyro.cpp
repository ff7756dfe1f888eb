// The gyro's sequence counter: gaps and repeats counted, a stale or broken stream stops the platform.
#include "devices/platform/can_protocol.hpp"
#include "devices/platform/dry_run.hpp"
#include "devices/platform/gyro_sequence.hpp"

#include <doctest/doctest.h>

#include <string>

using namespace labseq::platform;
using labseq::ActionStatus;

TEST_CASE("gyro sequence: in order is fresh, a gap counts its lost frames, a repeat or an older frame is stale") {
  GyroSequence seq;
  CHECK(seq.accept(250, 0.00) == GyroSequence::Verdict::Fresh);  // the first frame sets the counter
  for (uint8_t s : {251, 252, 253, 254, 255, 0, 1}) CHECK(seq.accept(s, 0.01) == GyroSequence::Verdict::Fresh);  // wraps
  CHECK(seq.lost() == 0);
  CHECK(seq.accept(4, 0.02) == GyroSequence::Verdict::Fresh);  // 2 and 3 lost
  CHECK(seq.lost() == 2);
  CHECK(seq.lastGapFrom() == 1);
  CHECK(seq.lastGapTo() == 4);
  CHECK(seq.accept(4, 0.03) == GyroSequence::Verdict::Stale);  // repeated
  CHECK(seq.accept(3, 0.04) == GyroSequence::Verdict::Stale);  // older
  CHECK(seq.repeats() == 2);
  CHECK(seq.irregularInWindow() == 4);
  CHECK(seq.accept(5, 1.5) == GyroSequence::Verdict::Fresh);  // a new window
  CHECK(seq.irregularInWindow() == 0);
  CHECK(seq.lost() == 2);
}

TEST_CASE("decodeGyro hands out the sequence counter") {
  double rate = 0;
  uint8_t s = 0;
  REQUIRE(can::decodeGyro(can::gyro(0.25, 77), rate, s));
  CHECK(rate == doctest::Approx(0.25));
  CHECK(s == 77);
}

namespace {

// Drives towards the centrifuge, then applies the gyro fault; returns the steps until the action ended.
int faultWhileDriving(DryRun& dr, uint8_t sequenceStep, ActionStatus& st) {
  dr.place(dr.platform.map().station("charger")->pose);
  for (int i = 0; i < 10; ++i) dr.step(0.01);
  REQUIRE(dr.platform.startMove("centrifuge").ok());
  for (int i = 0; i < 200; ++i) REQUIRE(dr.step(0.01) == ActionStatus::Running);
  dr.sim.setGyroSequenceStep(sequenceStep);
  st = ActionStatus::Running;
  int steps = 0;
  while (st == ActionStatus::Running && steps < 200) {
    st = dr.step(0.01);
    ++steps;
  }
  return steps;
}

}  // namespace

TEST_CASE("a gyro that resends a stale sample stops the platform with a clear error") {
  auto map = Map::load("scripts/lab.map");
  REQUIRE(map.ok());
  DryRun dr(*map);
  ActionStatus st;
  const int steps = faultWhileDriving(dr, 0, st);
  CHECK(st == ActionStatus::Failed);
  CHECK(steps <= 7);  // the 50 ms timeout: stale frames are not fresh ones
  const std::string why = dr.platform.failure();
  CHECK(why.find("CAN fault: no fresh gyro frame (id 0x182) for 0.0") == 0);
  CHECK(why.find("stale frames repeat sequence") != std::string::npos);
  CHECK(why.find("; platform stopped") != std::string::npos);
  CHECK(dr.platform.gyroSequence().repeats() >= 5);
  for (int i = 0; i < 100; ++i) dr.step(0.01);
  CHECK(dr.sim.wheelSpeedRight() == 0.0);
  CHECK(dr.sim.wheelSpeedLeft() == 0.0);
}

TEST_CASE("a gyro stream with gaps is counted, and too many lost frames stop the platform") {
  auto map = Map::load("scripts/lab.map");
  REQUIRE(map.ok());
  DryRun dr(*map);
  ActionStatus st;
  const int steps = faultWhileDriving(dr, 3, st);  // two frames lost between every two
  CHECK(st == ActionStatus::Failed);
  CHECK(steps <= 4);  // the third gap passes the limit of 5 within a second
  const std::string why = dr.platform.failure();
  CHECK(why.find("CAN fault: gyro stream broken (id 0x182): 6 frames lost or stale within 1.0 s (limit 5; last gap ") == 0);
  CHECK(dr.platform.gyroSequence().lost() == 6);
  for (int i = 0; i < 100; ++i) dr.step(0.01);
  CHECK(dr.sim.wheelSpeedRight() == 0.0);
}
