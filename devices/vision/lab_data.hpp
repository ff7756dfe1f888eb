// The lab's colors and the label layouts of its devices (scripts/models/labels.txt).
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "devices/common/result.hpp"
#include "devices/vision/color_set.hpp"

namespace labseq::vision {

// A colored label in the device plane; all lengths in metres, angles in radians.
struct LabelShape {
  enum class Kind { Disc, Rect };
  Kind kind = Kind::Disc;
  std::string color;
  double x = 0.0;
  double y = 0.0;
  double z = 0.0;           // height above the device plane (towards the camera)
  double radius = 0.0;      // disc
  double width = 0.0;       // rect
  double length = 0.0;      // rect
  double angle = 0.0;       // rect orientation about z
  double saturation = 60.0; // chroma magnitude in U/V units
  double luma = 110.0;
};

// A rack position: a marker disc of the slot color when free; a tube cap of the cap color when full.
struct SlotDef {
  double x = 0.0;
  double y = 0.0;
  double radius = 0.0;
};

struct DeviceLayout {
  std::string name;
  std::vector<LabelShape> labels;
  std::string slotColor;
  std::string capColor;
  std::vector<SlotDef> slots;
};

struct LabData {
  std::vector<Color> colors;
  std::vector<DeviceLayout> devices;
  SimilarityParams similarity;  // `similarity maxima` (the paper, default) or `similarity fixed RXMAX RYMAX`

  const DeviceLayout* device(std::string_view name) const;
  std::optional<double> colorAngle(std::string_view name) const;
  Result<ColorSet> colorSet() const { return colorSet(similarity); }
  Result<ColorSet> colorSet(SimilarityParams params) const;
};

// Parses the text format documented in docs/vision.md; errors carry origin:line.
Result<LabData> parseLabData(std::string_view text, std::string_view origin);
Result<LabData> loadLabData(const std::string& path);

}  // namespace labseq::vision
