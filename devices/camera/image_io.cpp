#include "camera/image_io.hpp"

#include <opencv2/imgcodecs.hpp>

namespace labseq::vision {

Result<YuvFrame> loadImage(const std::string& path) {
  const cv::Mat bgr = cv::imread(path, cv::IMREAD_COLOR);
  if (bgr.empty()) {
    return Error{"cannot read image " + path + " (missing, empty or not an image)"};
  }
  YuvFrame f;
  if (Status s = fromBgr(bgr, f); !s) {
    return Error{path + ": " + s.message()};
  }
  return f;
}

Status saveImage(const YuvFrame& frame, const std::string& path) {
  if (Status s = validate(frame); !s) {
    return s;
  }
  cv::Mat bgr;
  toBgr(frame, bgr);
  if (!cv::imwrite(path, bgr)) {
    return Error{"cannot write image " + path};
  }
  return {};
}

}  // namespace labseq::vision
