// A device model: colors and centres of gravity of its regions in ONE training image.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "devices/vision/color_set.hpp"
#include "devices/vision/frame.hpp"
#include "devices/vision/regions.hpp"

namespace labseq::vision {

struct ModelPoint {
  std::string color;
  double x = 0.0;  // COG, luma pixel coordinates of the training image
  double y = 0.0;
  double area = 0.0;
};

struct Model {
  std::string device;
  int width = 0;   // training image size
  int height = 0;
  std::vector<ModelPoint> points;  // used for matching
  double lseLimit = 0.0;           // luma pixels (RMS); 0: the engine's MatchParams::lseLimit
  std::string slotColor;           // storage racks: marker color of a free slot
  std::string capColor;            // and tube cap color of a full one
  std::vector<ModelPoint> slots;   // slot positions, in rack order (row-major)
};

struct TeachOptions {
  std::string slotColor;  // regions of these colors become slots, not model points
  std::string capColor;
};

// Builds the model from the regions of a training image. Refuses an image with fewer than two points.
Result<Model> teach(const YuvFrame& image, const ColorSet& colors, std::string_view device,
                    const TeachOptions& options = {}, const RegionParams& regions = {});
// teach() and write `<directory>/<device>.model`.
Result<Model> teachToFile(const YuvFrame& image, const ColorSet& colors, std::string_view device,
                          const std::string& directory, const TeachOptions& options = {},
                          const RegionParams& regions = {});

std::string formatModel(const Model& model);
Result<Model> parseModel(std::string_view text, std::string_view origin);
Result<> saveModel(const Model& model, const std::string& path);
Result<Model> loadModel(const std::string& path);
// Every `*.model` file in a directory, sorted by device name.
Result<std::vector<Model>> loadModels(const std::string& directory);

}  // namespace labseq::vision
