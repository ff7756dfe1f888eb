#include "devices/vision/default_lab.hpp"

#include "devices/vision/sim_camera.hpp"

namespace labseq::vision {

Result<Model> teachSimulated(const LabData& lab, const ColorSet& colors, const DeviceLayout& device,
                             const CameraModel& camera) {
  SimCamera cam(lab, device, camera, kTeachSeed);
  YuvFrame frame;
  if (Result<> s = cam.grab(frame); !s) {
    return s.error();
  }
  return teach(frame, colors, device.name, TeachOptions{device.slotColor, device.capColor});
}

Result<> regenerateModels(const LabData& lab, const std::string& directory, const CameraModel& camera) {
  Result<ColorSet> colors = lab.colorSet();
  if (!colors) {
    return colors.error();
  }
  for (const DeviceLayout& d : lab.devices) {
    Result<Model> m = teachSimulated(lab, *colors, d, camera);
    if (!m) {
      return m.error();
    }
    if (Result<> s = saveModel(*m, directory + "/" + d.name + ".model"); !s) {
      return s;
    }
  }
  return {};
}

}  // namespace labseq::vision
