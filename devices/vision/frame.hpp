// A camera frame in planar CCIR-601 YUV 4:2:0: full-resolution luma, half-resolution chroma.
#pragma once

#include <opencv2/core.hpp>

#include "devices/common/result.hpp"

namespace labseq::vision {

// u and v are stored with the usual +128 offset. Chroma pixel (i, j) covers luma pixels
// (2i..2i+1, 2j..2j+1), so its centre is at luma coordinates (2i + 0.5, 2j + 0.5).
struct YuvFrame {
  cv::Mat y;  // CV_8UC1, rows x cols
  cv::Mat u;  // CV_8UC1, rows/2 x cols/2
  cv::Mat v;  // CV_8UC1, rows/2 x cols/2

  int width() const { return y.cols; }
  int height() const { return y.rows; }
  // Allocates the planes for a width x height frame (no-op when they already have that size).
  void create(int width, int height);
};

// Checks plane types and sizes; a clear error for an empty or inconsistent frame.
Result<> validate(const YuvFrame& frame);

// Conversions used by the real camera backend, debug pictures and the OpenCV anchor benchmark.
Result<> fromBgr(const cv::Mat& bgr, YuvFrame& out);
void toBgr(const YuvFrame& frame, cv::Mat& bgr);

}  // namespace labseq::vision
