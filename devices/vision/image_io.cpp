#include "devices/vision/image_io.hpp"

#include "devices/vision/png_file.hpp"

namespace labseq::vision {

Result<YuvFrame> loadImage(const std::string& path) {
  Result<cv::Mat> bgr = readPngBgr(path);
  if (!bgr) {
    return bgr.error();
  }
  YuvFrame f;
  if (Result<> s = fromBgr(*bgr, f); !s) {
    return Error{s.error().code, path + ": " + s.error().message};
  }
  return f;
}

Result<> saveImage(const YuvFrame& frame, const std::string& path) {
  if (Result<> s = validate(frame); !s) {
    return s;
  }
  cv::Mat bgr;
  toBgr(frame, bgr);
  return writePng(path, bgr);
}

}  // namespace labseq::vision
