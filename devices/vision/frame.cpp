#include "devices/vision/frame.hpp"

#include <string>

#include <opencv2/imgproc.hpp>

namespace labseq::vision {

void YuvFrame::create(int width, int height) {
  y.create(height, width, CV_8UC1);
  u.create(height / 2, width / 2, CV_8UC1);
  v.create(height / 2, width / 2, CV_8UC1);
}

Result<> validate(const YuvFrame& f) {
  if (f.y.empty() || f.u.empty() || f.v.empty()) {
    return Error{ErrorCode::Invalid, "empty image: a YUV frame needs Y, U and V planes"};
  }
  if (f.y.type() != CV_8UC1 || f.u.type() != CV_8UC1 || f.v.type() != CV_8UC1) {
    return Error{ErrorCode::Invalid, "corrupt image: Y, U and V planes must be 8-bit single-channel"};
  }
  if (f.y.cols < 4 || f.y.rows < 4 || f.y.cols % 2 != 0 || f.y.rows % 2 != 0) {
    return Error{ErrorCode::Invalid, "corrupt image: luma size " + std::to_string(f.y.cols) + "x" + std::to_string(f.y.rows) +
                 " must be even and at least 4x4"};
  }
  if (f.u.size() != f.v.size() || f.u.cols != f.y.cols / 2 || f.u.rows != f.y.rows / 2) {
    return Error{ErrorCode::Invalid, "corrupt image: chroma planes must be 4:2:0, i.e. " + std::to_string(f.y.cols / 2) + "x" +
                 std::to_string(f.y.rows / 2) + ", got " + std::to_string(f.u.cols) + "x" + std::to_string(f.u.rows)};
  }
  return {};
}

Result<> fromBgr(const cv::Mat& bgr, YuvFrame& out) {
  if (bgr.empty() || bgr.type() != CV_8UC3 || bgr.cols % 2 != 0 || bgr.rows % 2 != 0) {
    return Error{ErrorCode::Invalid, "camera delivered an empty or non-BGR frame with odd size"};
  }
  cv::Mat i420;
  cv::cvtColor(bgr, i420, cv::COLOR_BGR2YUV_I420);  // rows*3/2 x cols: Y, then U, then V planes
  const int w = bgr.cols;
  const int h = bgr.rows;
  out.create(w, h);
  i420.rowRange(0, h).copyTo(out.y);
  // The U and V planes are stored packed, two chroma rows per I420 row.
  cv::Mat uPacked = i420.rowRange(h, h + h / 4).clone().reshape(1, h / 2);
  cv::Mat vPacked = i420.rowRange(h + h / 4, h + h / 2).clone().reshape(1, h / 2);
  uPacked.copyTo(out.u);
  vPacked.copyTo(out.v);
  return {};
}

void toBgr(const YuvFrame& f, cv::Mat& bgr) {
  const int w = f.width();
  const int h = f.height();
  cv::Mat i420(h * 3 / 2, w, CV_8UC1);
  f.y.copyTo(i420.rowRange(0, h));
  f.u.clone().reshape(1, h / 4).copyTo(i420.rowRange(h, h + h / 4));
  f.v.clone().reshape(1, h / 4).copyTo(i420.rowRange(h + h / 4, h + h / 2));
  cv::cvtColor(i420, bgr, cv::COLOR_YUV2BGR_I420);
}

}  // namespace labseq::vision
