#include "devices/robot/places.hpp"

#include <cstdio>

#include "devices/vision/lab_data.hpp"

namespace labseq::robot {

std::string_view deviceProperty(const vm::Device& d, std::string_view key) {
  for (const auto& [k, v] : d.properties)
    if (k == key) return v;
  return {};
}

std::string deviceModel(const vm::Device& d) {
  const std::string_view m = deviceProperty(d, "model");
  return m.empty() ? d.name : std::string(m);
}

bool devicePlaces(const vm::Device& d, const vision::LabData& lab, const std::string& modelDir, std::vector<PlaceSpec>& out, std::string& why) {
  out.clear();
  const std::string_view kind = deviceProperty(d, "kind");
  const vm::DeviceFrameDef* grip = nullptr;
  for (const auto& f : d.frames)
    if (f.name == "grip") grip = &f;
  const Eigen::Isometry3d g = grip ? grip->pose : Eigen::Isometry3d::Identity();
  char name[32];
  if (kind == "rack") {
    const std::string model = deviceModel(d);
    const vision::DeviceLayout* layout = lab.device(model);
    if (!layout || layout->slots.empty()) {
      why = "rack '" + d.name + "': model '" + model + "' has no slots in " + modelDir + "/labels.txt";
      return false;
    }
    for (std::size_t s = 0; s < layout->slots.size(); ++s) {
      std::snprintf(name, sizeof name, "slot%zu", s + 1);
      Eigen::Isometry3d at = Eigen::Isometry3d::Identity();
      at.translation() = Eigen::Vector3d(layout->slots[s].x, layout->slots[s].y, 0);
      out.push_back({name, at * g});
    }
  } else if (kind == "fridge") {
    for (int s = 1; s <= 16; ++s) {  // slot1, slot2, ... up to the first one missing
      std::snprintf(name, sizeof name, "slot%d", s);
      const vm::DeviceFrameDef* slot = nullptr;
      for (const auto& f : d.frames)
        if (f.name == name) slot = &f;
      if (!slot) break;
      out.push_back({name, slot->pose * g});
    }
  } else if (kind == "sampler" || kind == "centrifuge" || kind == "cedex") {
    if (!grip) {
      why = "device '" + d.name + "' (" + std::string(kind) + ") needs a frame 'grip' (where a tube stands)";
      return false;
    }
    out.push_back({kind == "centrifuge" ? "cage" : kind == "cedex" ? "disk" : "holder", g});
  }
  return true;
}

}  // namespace labseq::robot
