#pragma once
// What the lab's devices tell the robot (docs/robot.md, "The lab devices"). The robot works every
// device with its arm (a button, a lid, a seat for a tube) and needs from each only what it reports
// of a tube it worked on: the sampler filled the tube seated in it, the pipette gave liquid to the
// tube at its needle, the centrifuge's run spun the tube in its cage. One interface serves all of
// them, since each report has the same shape (and the charger its contacts); a real lab connects each device's own output (a
// status line, a result file) to it. The robot's sample tracking applies the reports
// (robot::SampleTracker::heldNowHolds, placeNowHolds).
#include <cstdint>

namespace labseq::robot {

struct DeviceReport {
  enum class Tube : uint8_t {
    InGripper,  // the tube the robot holds (seated in the sampler, at the pipette's needle)
    AtPlace,    // the tube standing at one of the device's places (the centrifuge's cage)
  };
  int device = -1;            // the scripts' device index
  Tube tube = Tube::InGripper;
  int place = 0;              // AtPlace: the device's place index
  char contents[24] = {};     // what the tube holds now: "sample", "spun", "supernatant", ...
};

class LabDevices {
 public:
  virtual ~LabDevices() = default;
  // The next report since the last call, in the order the devices made them; false when there is
  // none. Never blocks or allocates: the realtime loop drains it.
  virtual bool nextReport(DeviceReport& out) = 0;
  // The charger's contacts are closed: the platform stands docked (it charges).
  virtual bool charging() const = 0;
};

}  // namespace labseq::robot
