// Image files <-> YUV frames, for `labseq teach DEVICE IMAGE` and `labseq vision IMAGE`.
#pragma once

#include <string>

#include "devices/vision/frame.hpp"

namespace labseq::vision {

// Reads a PNG (the format the robot's snapshots are written in) as planar YUV 4:2:0.
Result<YuvFrame> loadImage(const std::string& path);
// Writes a frame as a (BGR) PNG; re-reading it gives the frame back up to color-conversion rounding.
Result<> saveImage(const YuvFrame& frame, const std::string& path);

}  // namespace labseq::vision
