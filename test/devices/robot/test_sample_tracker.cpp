// Sample tracking on the robot's side (docs/robot.md, "The inventory"): grasps and releases at the
// places the robot believes the tool was at, what the devices report, the journal record.
#include <doctest/doctest.h>

#include <nlohmann/json.hpp>
#include <cstdio>
#include <string>

#include "devices/robot/sample_tracker.hpp"

using namespace labseq::robot;

namespace {

Eigen::Isometry3d at(double x, double y, double z) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.translation() = Eigen::Vector3d(x, y, z);
  return t;
}

// A rack of three places 2 cm apart at x = 0.5 m, and a waste bin at another station.
struct Lab {
  SampleTracker tracker;
  int rack, waste, tubeA, tubeB;
  Eigen::Isometry3d rackFrame = at(0.5, 0, 0);  // where the robot believes the rack is
  bool atRack = true;
  Whereabouts here{[this](int dev) { return dev == rack ? atRack : !atRack; }, [this](int dev) { return dev == rack ? rackFrame : at(0, 0, 0); }};
  Lab() {
    rack = tracker.addDevice("storage", false, false);
    for (int s = 0; s < 3; ++s) tracker.addPlace(rack, "slot" + std::to_string(s + 1), at(0, 0.02 * s, 0));
    waste = tracker.addDevice("waste", true, false);
    tubeA = tracker.addTube({"BC000001", false, true, ""});
    tubeB = tracker.addTube({"NU000002", false, false, "sample"});
    tracker.stock(rack, 0, tubeA);
    tracker.stock(rack, 1, tubeB);
  }
  nlohmann::json record() const { return nlohmann::json::parse(tracker.json()); }
};

}  // namespace

TEST_CASE("a grasp at a full place takes its tube; a release at a free place puts it there") {
  Lab lab;
  std::string why;
  REQUIRE(lab.tracker.grasped(at(0.5005, 0.0, 0.002), lab.here, why));  // 0.5 mm and 2 mm off slot1
  CHECK(lab.tracker.held() == lab.tubeA);
  CHECK(lab.tracker.at(lab.rack, 0) == SampleTracker::kNone);
  CHECK(lab.tracker.revision() == 1);
  CHECK(lab.record()["gripper"]["barcode"] == "BC000001");
  CHECK_FALSE(lab.record()["inventory"]["devices"]["storage"]["places"].contains("slot1"));

  REQUIRE(lab.tracker.released(at(0.5, 0.04, 0), lab.here, why));  // slot3 is free
  CHECK(lab.tracker.held() == SampleTracker::kNone);
  CHECK(lab.tracker.at(lab.rack, 2) == lab.tubeA);
  CHECK(lab.tracker.revision() == 2);
  CHECK(lab.record()["gripper"].is_null());
  CHECK(lab.record()["inventory"]["devices"]["storage"]["places"]["slot3"]["barcode"] == "BC000001");
}

TEST_CASE("a grasp away from every full place changes nothing and says why") {
  Lab lab;
  std::string why;
  CHECK_FALSE(lab.tracker.grasped(at(0.5, 0.04, 0), lab.here, why));  // slot3 is free by the inventory
  CHECK(why.find("no place the inventory knows") != std::string::npos);
  CHECK_FALSE(lab.tracker.grasped(at(0.507, 0.0, 0), lab.here, why));  // 7 mm off slot1: more than 5 mm
  CHECK_FALSE(lab.tracker.grasped(at(0.5, 0.0, 0.015), lab.here, why));  // 15 mm above it: more than 10 mm
  CHECK(lab.tracker.held() == SampleTracker::kNone);
  CHECK(lab.tracker.at(lab.rack, 0) == lab.tubeA);
  CHECK(lab.tracker.revision() == 0);
}

TEST_CASE("the places are where the robot believes the device is, and only at its station") {
  Lab lab;
  std::string why;
  lab.rackFrame = at(0.53, 0, 0);  // the camera measured the rack 3 cm further
  CHECK_FALSE(lab.tracker.grasped(at(0.5, 0, 0), lab.here, why));
  REQUIRE(lab.tracker.grasped(at(0.53, 0, 0), lab.here, why));
  CHECK(lab.tracker.held() == lab.tubeA);

  Lab away;
  away.atRack = false;  // the platform stands at the waste bin's station
  CHECK_FALSE(away.tracker.grasped(at(0.5, 0, 0), away.here, why));
}

TEST_CASE("a release over a waste bin disposes of the tube; elsewhere it is reported") {
  Lab lab;
  std::string why;
  REQUIRE(lab.tracker.grasped(at(0.5, 0.02, 0), lab.here, why));  // slot2: NU000002
  CHECK_FALSE(lab.tracker.released(at(0.9, 0.5, 0), lab.here, why));  // at the rack, over no place
  CHECK(why.find("NU000002") != std::string::npos);
  CHECK(lab.tracker.held() == SampleTracker::kNone);  // the gripper opened: the robot holds nothing

  Lab bin;
  REQUIRE(bin.tracker.grasped(at(0.5, 0.02, 0), bin.here, why));
  bin.atRack = false;  // drove to the waste bin
  CHECK(bin.tracker.released(at(0.1, 0.1, 0.1), bin.here, why));
  const nlohmann::json places = bin.record()["inventory"]["devices"]["storage"]["places"];
  CHECK(places.size() == 1);
  CHECK(places.contains("slot1"));
  CHECK_FALSE(bin.record()["inventory"]["devices"].contains("waste"));  // a bin has no places
}

TEST_CASE("what the devices report changes what a tube holds, once") {
  Lab lab;
  std::string why;
  lab.tracker.placeNowHolds(lab.rack, 1, "spun");
  CHECK(lab.tracker.tube(lab.tubeB).contents == "spun");
  CHECK(lab.tracker.revision() == 1);
  lab.tracker.placeNowHolds(lab.rack, 1, "spun");  // the same again: no change to journal
  lab.tracker.placeNowHolds(lab.rack, 2, "sample");  // a free place: nothing to update
  CHECK(lab.tracker.revision() == 1);
  REQUIRE(lab.tracker.grasped(at(0.5, 0, 0), lab.here, why));
  lab.tracker.heldNowHolds("supernatant");
  CHECK(lab.record()["gripper"]["contents"] == "supernatant");
  CHECK(lab.tracker.revision() == 3);
}

TEST_CASE("the first full or free place, and a device that holds none") {
  Lab lab;
  CHECK(lab.tracker.firstPlace(lab.rack, true) == 0);
  CHECK(lab.tracker.firstPlace(lab.rack, false) == 2);
  CHECK_FALSE(lab.tracker.holdsNone(lab.rack));
  const int empty = lab.tracker.addDevice("cedexstorage", false, true);
  lab.tracker.addPlace(empty, "slot1", at(0, 0, 0));
  CHECK(lab.tracker.holdsNone(empty));
  CHECK(lab.tracker.declaredEmpty(empty));
  CHECK(lab.record()["inventory"]["devices"]["cedexstorage"]["empty"] == true);
}

TEST_CASE("a device's report reaches the tube it names; one naming no place the robot knows is dropped") {
  Lab lab;
  DeviceReport spun;
  spun.device = lab.rack;
  spun.tube = DeviceReport::Tube::AtPlace;
  spun.place = 1;
  std::snprintf(spun.contents, sizeof spun.contents, "spun");
  lab.tracker.apply(spun);
  CHECK(lab.tracker.tube(lab.tubeB).contents == "spun");
  DeviceReport wrong = spun;
  wrong.place = 7;
  std::snprintf(wrong.contents, sizeof wrong.contents, "sample");
  lab.tracker.apply(wrong);
  wrong.place = 1;
  wrong.device = 9;
  lab.tracker.apply(wrong);
  CHECK(lab.tracker.tube(lab.tubeB).contents == "spun");
  CHECK(lab.tracker.revision() == 1);
  std::string why;
  REQUIRE(lab.tracker.grasped(at(0.5, 0, 0), lab.here, why));
  DeviceReport filled;
  filled.device = lab.rack;
  std::snprintf(filled.contents, sizeof filled.contents, "sample");
  lab.tracker.apply(filled);
  CHECK(lab.tracker.tube(lab.tubeA).contents == "sample");
}
