#pragma once
// Sample tracking (docs/robot.md, "The inventory"): the robot's own copy of which places hold
// which tubes. It starts from the inventory and follows what the robot did and what the devices
// told it: a grasp the gripper felt removes the tube from the place the robot believes the tool
// was at, a release puts it into a free place there (or over a waste bin: disposed of), a device
// that filled or spun a tube updates what the tube holds. It never sees the lab's truth: where a
// device is comes from the robot's own belief (the camera's measurement, else the reported
// platform pose), given per call as Whereabouts.
#include <Eigen/Geometry>
#include <cstdint>
#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include "devices/robot/lab_devices.hpp"

namespace labseq::robot {

struct TrackedTube {
  std::string id;        // the label's code, or the id the lab made up for an unlabelled tube
  bool cedex = false;    // a CEDEX cup, else a nunc tube
  bool labelled = false; // it carries a barcode label (id is its code)
  std::string contents;  // what the robot knows it holds: "" (empty), "sample", "spun", ...
};

// What the robot believes of the devices right now.
struct Whereabouts {
  std::function<bool(int dev)> reachable;              // the device is at the station the platform stands at
  std::function<Eigen::Isometry3d(int dev)> frame;     // the device's frame in the arm base frame
};

class SampleTracker {
 public:
  static constexpr int kNone = -1;

  // The lab's devices and their places, in the scripts' device order (index = device).
  int addDevice(std::string name, bool wasteBin, bool declaredEmpty);
  void addPlace(int dev, std::string name, const Eigen::Isometry3d& grip);  // grip: the tool pose gripping there (device frame)
  int addTube(TrackedTube tube);                                            // its index
  void stock(int dev, int place, int tube);                                 // the inventory puts it there
  void stockGripper(int tube);                                              // ... or in the gripper
  void declareEmpty(int dev) { devices_[dev].declaredEmpty = true; }        // the inventory says it holds nothing, on purpose
  void setOrigin(std::string origin) { origin_ = std::move(origin); }       // where it started from ("lab.json"), for messages
  const std::string& origin() const { return origin_; }

  // After a gripper close that felt a tube: the tube of the full place nearest the tool (5 mm
  // across, 10 mm in height) is held now. False with why if no place it knows is there.
  bool grasped(const Eigen::Isometry3d& tcp, const Whereabouts& where, std::string& why);
  // After a gripper open with a tube: it stands in the free place nearest the tool, or it was
  // disposed of (a waste bin here). False with why if neither.
  bool released(const Eigen::Isometry3d& tcp, const Whereabouts& where, std::string& why);
  // What a device reports it did to a tube: to the tube the robot holds, or to the one at a place.
  void heldNowHolds(std::string_view contents);
  void placeNowHolds(int dev, int place, std::string_view contents);
  void apply(const DeviceReport& report);  // one of the two, as the device said
  // The gripper no longer holds the tube it held (it slipped out): it is in no place the robot knows.
  void lost();

  int held() const { return held_; }
  int at(int dev, int place) const { return devices_[dev].places[place].tube; }
  // The first place of dev that is full (or free) by the inventory, kNone if there is none.
  int firstPlace(int dev, bool full) const;
  bool holdsNone(int dev) const { return firstPlace(dev, true) == kNone; }
  bool declaredEmpty(int dev) const { return devices_[dev].declaredEmpty; }
  std::size_t placeCount(int dev) const { return devices_[dev].places.size(); }
  const std::string& placeName(int dev, int place) const { return devices_[dev].places[place].name; }
  const Eigen::Isometry3d& placeGrip(int dev, int place) const { return devices_[dev].places[place].grip; }
  const TrackedTube& tube(int index) const { return tubes_[index]; }

  // As a journal record: {"inventory": <an inventory file, format 1>, "gripper": <tube or null>}.
  std::string json() const;
  uint64_t revision() const { return revision_; }  // counts its changes

 private:
  struct Place {
    std::string name;
    Eigen::Isometry3d grip;
    int tube = kNone;
  };
  struct Device {
    std::string name;
    bool wasteBin = false, declaredEmpty = false;
    std::vector<Place> places;
  };
  bool nearestPlace(bool full, const Eigen::Isometry3d& tcp, const Whereabouts& where, int& dev, int& place) const;

  std::vector<Device> devices_;
  std::vector<TrackedTube> tubes_;
  int held_ = kNone;
  uint64_t revision_ = 0;
  std::string origin_ = "the built-in inventory";
};

}  // namespace labseq::robot
