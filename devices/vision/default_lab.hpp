// Teaching models from the simulated camera: how scripts/models/<device>.model are generated.
#pragma once

#include <cstdint>
#include <string>

#include "devices/vision/camera_model.hpp"
#include "devices/vision/lab_data.hpp"
#include "devices/vision/model.hpp"

namespace labseq::vision {

inline constexpr std::uint64_t kTeachSeed = 601;  // noise seed of the training images

// Images the device at zero displacement under normal light and teaches its model.
Result<Model> teachSimulated(const LabData& lab, const ColorSet& colors, const DeviceLayout& device,
                             const CameraModel& camera = {});
// Regenerates `<directory>/<device>.model` for every device of the lab.
Result<> regenerateModels(const LabData& lab, const std::string& directory, const CameraModel& camera = {});

}  // namespace labseq::vision
