// PNG files through libpng, for camera snapshots, teach images and debug pictures. OpenCV's
// imgcodecs would do the same, but on Debian it loads some 120 shared libraries (GDAL, DICOM, ...)
// into every process that links it, which costs `labseq` a tenth of a second at each start.
#pragma once

#include <string>

#include <opencv2/core.hpp>

#include "devices/common/result.hpp"

namespace labseq::vision {

// Writes an 8-bit gray (CV_8UC1) or BGR (CV_8UC3) image.
Result<> writePng(const std::string& path, const cv::Mat& image);
// Reads any PNG (gray, palette, alpha, 16-bit are converted) as 8-bit BGR.
Result<cv::Mat> readPngBgr(const std::string& path);

}  // namespace labseq::vision
