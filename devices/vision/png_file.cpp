#include "devices/vision/png_file.hpp"

#include <png.h>

namespace labseq::vision {

namespace {

// libpng's simplified API keeps its state in a png_image that must be freed on every path.
struct PngImage {
  png_image image{};
  PngImage() { image.version = PNG_IMAGE_VERSION; }
  ~PngImage() { png_image_free(&image); }
  std::string why() const { return image.message[0] ? std::string(image.message) : std::string("unknown libpng error"); }
};

}  // namespace

Result<> writePng(const std::string& path, const cv::Mat& image) {
  if (image.empty() || image.depth() != CV_8U || (image.channels() != 1 && image.channels() != 3)) {
    return Error{ErrorCode::Invalid, "cannot write image " + path + ": only 8-bit gray or BGR images are written"};
  }
  PngImage png;
  png.image.width = static_cast<png_uint_32>(image.cols);
  png.image.height = static_cast<png_uint_32>(image.rows);
  png.image.format = image.channels() == 1 ? PNG_FORMAT_GRAY : PNG_FORMAT_BGR;
  // The row stride is the Mat's own, so a region of a larger image is written without a copy.
  if (!png_image_write_to_file(&png.image, path.c_str(), 0, image.data, static_cast<png_int_32>(image.step[0]), nullptr)) {
    return Error{ErrorCode::Io, "cannot write image " + path + ": " + png.why()};
  }
  return {};
}

Result<cv::Mat> readPngBgr(const std::string& path) {
  PngImage png;
  if (!png_image_begin_read_from_file(&png.image, path.c_str())) {
    return Error{ErrorCode::Io, "cannot read image " + path + ": " + png.why()};
  }
  png.image.format = PNG_FORMAT_BGR;  // libpng converts gray, palette and 16-bit; alpha is composed on black
  if (png.image.width == 0 || png.image.height == 0 || png.image.width > 16384 || png.image.height > 16384) {
    return Error{ErrorCode::Invalid, "cannot read image " + path + ": " + std::to_string(png.image.width) + "x" + std::to_string(png.image.height) +
                 " is not a camera image size (at most 16384 on a side)"};
  }
  cv::Mat bgr(static_cast<int>(png.image.height), static_cast<int>(png.image.width), CV_8UC3);
  png_color black{0, 0, 0};
  if (!png_image_finish_read(&png.image, &black, bgr.data, static_cast<png_int_32>(bgr.step[0]), nullptr)) {
    return Error{ErrorCode::Io, "cannot read image " + path + ": " + png.why()};
  }
  return bgr;
}

}  // namespace labseq::vision
