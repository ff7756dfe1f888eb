// Similarity images and seed-fill region growing at chroma resolution.
#pragma once

#include <cstdint>
#include <vector>

#include <opencv2/core.hpp>

#include "devices/vision/color_set.hpp"
#include "devices/vision/frame.hpp"

namespace labseq::vision {

// A colored region reduced to color, similarity-weighted centre of gravity and area.
struct Region {
  int color = -1;        // index into the ColorSet
  double x = 0.0;        // COG in luma pixel coordinates (pixel centres at integers)
  double y = 0.0;
  double area = 0.0;     // in luma pixels
  std::uint8_t peak = 0; // best similarity inside (0..255)
};

// Thresholds are relative to the best pixel of the color in the frame (the paper's "brightest pixel"),
// which keeps them meaningful from overexposed to very dark illumination.
struct RegionParams {
  double seedFraction = 0.6;   // a region starts at a pixel >= seedFraction * best
  double growFraction = 0.35;  // and grows over neighbours >= growFraction * best
  int minPeak = 40;            // below this best similarity (of 255) the color is absent
  double minArea = 80.0;       // luma pixels; smaller regions are noise
  int maxRegionsPerColor = 16; // the largest ones are kept
};

// Computes the similarity image of one color at chroma resolution (for debug pictures and tests).
Result<> similarityImage(const YuvFrame& frame, const ColorSet& colors, int color, cv::Mat& out);

class RegionFinder {
 public:
  RegionFinder(const ColorSet& colors, RegionParams params = {});

  // Finds the regions of every color. Regions touching the image border are dropped (their COG
  // would be biased). After the first frame of a size nothing is allocated.
  Result<> find(const YuvFrame& frame, std::vector<Region>& out);

  const RegionParams& params() const { return params_; }
  const ColorSet& colors() const { return colors_; }

 private:
  struct Span {
    int x;
    int y;
  };
  void prepare(int cw, int ch);
  void growAll(int color, std::uint8_t best, std::vector<Region>& out);
  bool fill(std::uint8_t* sim, int seedX, int seedY, std::uint8_t grow, Region& region);

  const ColorSet& colors_;
  RegionParams params_;
  int cw_ = 0;
  int ch_ = 0;
  std::vector<std::uint16_t> index_;  // lutIndex(u, v) per chroma pixel
  std::vector<std::uint8_t> sim_;     // similarity image of the color being processed
  std::vector<Span> stack_;           // seed-fill stack, sized for the worst case
};

}  // namespace labseq::vision
