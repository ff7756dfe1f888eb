#include "devices/robot/sample_tracker.hpp"

#include <cmath>
#include <nlohmann/json.hpp>

namespace labseq::robot {

namespace {

constexpr double kAcross = 0.005;  // m: the tool this far off a place's axis is still at it
constexpr double kHeight = 0.010;  // m: ... and this far above or below its grip height

double lateral(const Eigen::Isometry3d& e) { return std::hypot(e.translation().x(), e.translation().y()); }

nlohmann::json tubeJson(const TrackedTube& t) {
  nlohmann::json j = {{"type", t.cedex ? "cedex" : "nunc"}};
  if (t.labelled) j["barcode"] = t.id;
  if (!t.contents.empty()) j["contents"] = t.contents;
  return j;
}

}  // namespace

int SampleTracker::addDevice(std::string name, bool wasteBin, bool declaredEmpty) {
  devices_.push_back({std::move(name), wasteBin, declaredEmpty, {}});
  return static_cast<int>(devices_.size() - 1);
}

void SampleTracker::addPlace(int dev, std::string name, const Eigen::Isometry3d& grip) {
  devices_[dev].places.push_back({std::move(name), grip, kNone});
}

int SampleTracker::addTube(TrackedTube tube) {
  tubes_.push_back(std::move(tube));
  return static_cast<int>(tubes_.size() - 1);
}

void SampleTracker::stock(int dev, int place, int tube) { devices_[dev].places[place].tube = tube; }
void SampleTracker::stockGripper(int tube) { held_ = tube; }

bool SampleTracker::nearestPlace(bool full, const Eigen::Isometry3d& tcp, const Whereabouts& where, int& dev, int& place) const {
  double best = kAcross;
  dev = place = kNone;
  for (std::size_t i = 0; i < devices_.size(); ++i) {
    if (devices_[i].places.empty() || !where.reachable(static_cast<int>(i))) continue;
    const Eigen::Isometry3d frame = where.frame(static_cast<int>(i));
    for (std::size_t p = 0; p < devices_[i].places.size(); ++p) {
      if ((devices_[i].places[p].tube != kNone) != full) continue;
      const Eigen::Isometry3d e = (frame * devices_[i].places[p].grip).inverse() * tcp;
      if (lateral(e) < best && std::abs(e.translation().z()) < kHeight) {
        best = lateral(e);
        dev = static_cast<int>(i);
        place = static_cast<int>(p);
      }
    }
  }
  return dev != kNone;
}

bool SampleTracker::grasped(const Eigen::Isometry3d& tcp, const Whereabouts& where, std::string& why) {
  if (held_ != kNone) {
    why = "the gripper closed again on tube " + tubes_[held_].id;
    return false;
  }
  int dev, place;
  if (!nearestPlace(true, tcp, where, dev, place)) {
    why = "the gripper closed on a tube at no place the inventory knows";
    return false;
  }
  held_ = devices_[dev].places[place].tube;
  devices_[dev].places[place].tube = kNone;
  ++revision_;
  return true;
}

bool SampleTracker::released(const Eigen::Isometry3d& tcp, const Whereabouts& where, std::string& why) {
  if (held_ == kNone) return true;  // an open with nothing in the gripper changes nothing
  const int tube = held_;
  held_ = kNone;
  ++revision_;
  int dev, place;
  if (nearestPlace(false, tcp, where, dev, place)) {
    devices_[dev].places[place].tube = tube;
    return true;
  }
  for (std::size_t i = 0; i < devices_.size(); ++i)
    if (devices_[i].wasteBin && where.reachable(static_cast<int>(i))) return true;  // disposed of
  why = "tube " + tubes_[tube].id + " was released at no place the inventory knows";
  return false;
}

void SampleTracker::heldNowHolds(std::string_view contents) {
  if (held_ == kNone || tubes_[held_].contents == contents) return;
  tubes_[held_].contents = contents;
  ++revision_;
}

void SampleTracker::placeNowHolds(int dev, int place, std::string_view contents) {
  const int t = devices_[dev].places[place].tube;
  if (t == kNone || tubes_[t].contents == contents) return;
  tubes_[t].contents = contents;
  ++revision_;
}

void SampleTracker::lost() {
  if (held_ == kNone) return;
  held_ = kNone;
  ++revision_;
}

void SampleTracker::apply(const DeviceReport& report) {
  if (report.tube == DeviceReport::Tube::InGripper) {
    heldNowHolds(report.contents);
    return;
  }
  if (report.device < 0 || static_cast<std::size_t>(report.device) >= devices_.size()) return;
  if (report.place < 0 || static_cast<std::size_t>(report.place) >= devices_[report.device].places.size()) return;
  placeNowHolds(report.device, report.place, report.contents);
}

int SampleTracker::firstPlace(int dev, bool full) const {
  const auto& places = devices_[dev].places;
  for (std::size_t p = 0; p < places.size(); ++p)
    if ((places[p].tube != kNone) == full) return static_cast<int>(p);
  return kNone;
}

std::string SampleTracker::json() const {
  nlohmann::json devices = nlohmann::json::object();
  for (const Device& d : devices_) {
    if (d.places.empty()) continue;
    nlohmann::json places = nlohmann::json::object();
    for (const Place& p : d.places)
      if (p.tube != kNone) places[p.name] = tubeJson(tubes_[p.tube]);
    devices[d.name] = places.empty() ? nlohmann::json{{"empty", true}} : nlohmann::json{{"places", places}};
  }
  nlohmann::json inventory = {{"format", 1}, {"devices", devices}};
  nlohmann::json held = held_ == kNone ? nlohmann::json(nullptr) : tubeJson(tubes_[held_]);
  return nlohmann::json{{"inventory", inventory}, {"gripper", held}}.dump();
}

}  // namespace labseq::robot
