// The simulated lab devices behind robot::LabDevices: reports come out in the order the lab's
// physics posted them, a full queue refuses rather than overwrites, long contents are cut.
#include <doctest/doctest.h>

#include <string>

#include "devices/lab/sim_lab_devices.hpp"

using namespace labseq::lab;
using labseq::robot::DeviceReport;

TEST_CASE("reports come out in order, each once") {
  SimLabDevices devices;
  CHECK(devices.reportHeld(0, "sample"));
  CHECK(devices.reportAtPlace(1, 0, "spun"));
  labseq::robot::LabDevices& robotSide = devices;
  DeviceReport r;
  REQUIRE(robotSide.nextReport(r));
  CHECK(r.device == 0);
  CHECK(r.tube == DeviceReport::Tube::InGripper);
  CHECK(std::string(r.contents) == "sample");
  REQUIRE(robotSide.nextReport(r));
  CHECK(r.device == 1);
  CHECK(r.tube == DeviceReport::Tube::AtPlace);
  CHECK(r.place == 0);
  CHECK(std::string(r.contents) == "spun");
  CHECK_FALSE(robotSide.nextReport(r));
}

TEST_CASE("a full queue refuses the next report and keeps the ones it holds") {
  SimLabDevices devices;
  for (std::size_t i = 0; i < SimLabDevices::kCapacity; ++i) REQUIRE(devices.reportAtPlace(static_cast<int>(i), 0, "spun"));
  CHECK_FALSE(devices.reportHeld(99, "sample"));
  DeviceReport r;
  REQUIRE(devices.nextReport(r));
  CHECK(r.device == 0);
  CHECK(devices.reportHeld(99, "sample"));  // room again
}

TEST_CASE("contents longer than a report holds are cut, NUL-terminated") {
  SimLabDevices devices;
  REQUIRE(devices.reportHeld(0, std::string(100, 'x')));
  DeviceReport r;
  REQUIRE(devices.nextReport(r));
  CHECK(std::string(r.contents) == std::string(sizeof r.contents - 1, 'x'));
}
