// The vision engine behind the script commands centerregion, confirmmodel and selectslot.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Geometry>

#include "devices/vision/camera_model.hpp"
#include "devices/vision/color_set.hpp"
#include "devices/vision/match.hpp"
#include "devices/vision/model.hpp"
#include "devices/vision/regions.hpp"

namespace labseq::vision {

struct EngineParams {
  RegionParams regions;
  MatchParams match;
  double slotRadius = 0.5;  // a slot's region must lie within this fraction of its marker size
};

struct Confirmation {
  Eigen::Isometry3d displacement = Eigen::Isometry3d::Identity();  // tool frame: x, y, rot z
  PlanarFit fit;                 // the same in image pixels
  double lse = 0.0;              // luma pixels (RMS)
  double runnerUpLse = 0.0;      // next-best device (infinity if none fits)
  std::string_view runnerUp;     // its name (empty if none)
};

enum class SlotState { Free, Full };

struct SlotSelection {
  int slot = -1;  // index in rack order (row-major)
  // The slot's pose in the tool frame at the imaging pose: translation to the slot centre in the
  // labelled plane, rotation = the rack's z rotation.
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  Confirmation device;
};

class VisionEngine {
 public:
  VisionEngine(ColorSet colors, CameraModel camera = {}, EngineParams params = {});
  VisionEngine(const VisionEngine&) = delete;
  VisionEngine& operator=(const VisionEngine&) = delete;

  Result<> addModel(const Model& model);
  Result<> loadModels(const std::string& directory);  // every *.model file in it

  // Regions of all colors, then every model ranked; the basis of the commands below.
  Result<> analyse(const YuvFrame& frame);
  const std::vector<Region>& regions() const { return regions_; }
  const std::vector<DeviceMatch>& ranking() const { return *ranking_; }

  // Displacement (tool frame, translation only) that centres the region of `color` nearest the image centre.
  Result<Eigen::Isometry3d> centerRegion(const YuvFrame& frame, std::string_view color);
  // Succeeds only if `device` is the unambiguous best match within the LSE limit.
  Result<Confirmation> confirmModel(const YuvFrame& frame, std::string_view device);
  // A free (marker visible) or full (cap visible) slot of a rack device, first in rack order.
  Result<SlotSelection> selectSlot(const YuvFrame& frame, std::string_view device, SlotState state);

  const ColorSet& colors() const { return colors_; }
  const CameraModel& camera() const { return camera_; }
  const EngineParams& params() const { return params_; }
  const Matcher& matcher() const { return matcher_; }

 private:
  Result<Confirmation> decide(std::string_view device) const;

  ColorSet colors_;
  CameraModel camera_;
  EngineParams params_;
  RegionFinder finder_;
  Matcher matcher_;
  std::vector<Region> regions_;
  const std::vector<DeviceMatch>* ranking_ = nullptr;
};

std::string formatLength(double metres);  // "0.35 mm"
std::string formatAngle(double radians);  // "0.12 deg"
std::string formatPixels(double pixels);  // "0.84 px"

}  // namespace labseq::vision
