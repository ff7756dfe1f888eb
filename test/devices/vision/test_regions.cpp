#include <doctest/doctest.h>

#include <cmath>
#include <numbers>

#include "devices/vision/regions.hpp"

using namespace labseq::vision;
using labseq::Result;

namespace {

struct Blob {
  double x, y, r;  // luma pixels
  double angle;    // U/V angle
  double sat;
};

// A grey frame with antialiased colored discs painted into the chroma planes.
YuvFrame syntheticFrame(const std::vector<Blob>& blobs) {
  YuvFrame f;
  f.create(640, 480);
  f.y.setTo(128);
  for (int cy = 0; cy < 240; ++cy) {
    for (int cx = 0; cx < 320; ++cx) {
      double u = 0.0;
      double v = 0.0;
      for (const Blob& b : blobs) {
        int inside = 0;
        for (int sy = 0; sy < 4; ++sy) {
          for (int sx = 0; sx < 4; ++sx) {  // 4x4 samples over the 2x2 luma pixels
            const double px = 2 * cx - 0.5 + (sx + 0.5) * 0.5;
            const double py = 2 * cy - 0.5 + (sy + 0.5) * 0.5;
            inside += std::hypot(px - b.x, py - b.y) <= b.r ? 1 : 0;
          }
        }
        u += inside / 16.0 * b.sat * std::cos(b.angle);
        v += inside / 16.0 * b.sat * std::sin(b.angle);
      }
      f.u.at<std::uint8_t>(cy, cx) = cv::saturate_cast<std::uint8_t>(128.0 + u);
      f.v.at<std::uint8_t>(cy, cx) = cv::saturate_cast<std::uint8_t>(128.0 + v);
    }
  }
  return f;
}

ColorSet twoColors() {
  ColorSet s;
  (void)s.add(Color{"blue", 347.0 * std::numbers::pi / 180.0});
  (void)s.add(Color{"yellow", 167.0 * std::numbers::pi / 180.0});
  return s;
}

}  // namespace

TEST_CASE("region growing finds each blob and its centre of gravity to a fraction of a pixel") {
  const ColorSet colors = twoColors();
  const double blue = colors.color(0).angle;
  const double yellow = colors.color(1).angle;
  const std::vector<Blob> blobs{{200.3, 150.7, 20.0, blue, 60.0},
                                {420.6, 300.2, 16.0, blue, 50.0},
                                {320.45, 240.9, 24.0, yellow, 60.0}};
  const YuvFrame f = syntheticFrame(blobs);
  RegionFinder finder(colors);
  std::vector<Region> regions;
  REQUIRE(finder.find(f, regions));
  REQUIRE(regions.size() == 3);
  for (const Blob& b : blobs) {
    const Region* hit = nullptr;
    for (const Region& r : regions) {
      if (std::hypot(r.x - b.x, r.y - b.y) < 3.0) {
        hit = &r;
      }
    }
    REQUIRE(hit != nullptr);
    CHECK(colors.color(hit->color).angle == b.angle);
    CHECK(std::abs(hit->x - b.x) < 0.2);
    CHECK(std::abs(hit->y - b.y) < 0.2);
    CHECK(hit->area == doctest::Approx(std::numbers::pi * b.r * b.r).epsilon(0.2));
  }
}

TEST_CASE("regions below the minimum area, touching the border or of an absent color are not reported") {
  const ColorSet colors = twoColors();
  const double blue = colors.color(0).angle;
  const YuvFrame f = syntheticFrame({{100.0, 100.0, 18.0, blue, 60.0},
                                     {300.0, 100.0, 3.0, blue, 60.0},     // too small
                                     {5.0, 300.0, 18.0, blue, 60.0}});    // cut by the border
  RegionFinder finder(colors);
  std::vector<Region> regions;
  REQUIRE(finder.find(f, regions));
  REQUIRE(regions.size() == 1);
  CHECK(regions[0].color == 0);
  CHECK(regions[0].x == doctest::Approx(100.0).epsilon(0.01));
}

TEST_CASE("a frame without any label color yields no regions") {
  const ColorSet colors = twoColors();
  RegionFinder finder(colors);
  std::vector<Region> regions{Region{}};
  REQUIRE(finder.find(syntheticFrame({}), regions));
  CHECK(regions.empty());
}

TEST_CASE("empty and corrupt frames are refused with a clear error") {
  const ColorSet colors = twoColors();
  RegionFinder finder(colors);
  std::vector<Region> regions;
  YuvFrame empty;
  const Result<> e = finder.find(empty, regions);
  CHECK_FALSE(e);
  CHECK(e.error().message.find("empty") != std::string::npos);
  YuvFrame bad;
  bad.y = cv::Mat(480, 640, CV_8UC1, cv::Scalar(0));
  bad.u = cv::Mat(480, 640, CV_8UC1, cv::Scalar(128));  // 4:4:4 chroma is not what we read
  bad.v = cv::Mat(480, 640, CV_8UC1, cv::Scalar(128));
  const Result<> c = finder.find(bad, regions);
  CHECK_FALSE(c);
  CHECK(c.error().message.find("4:2:0") != std::string::npos);
  bad.u = cv::Mat(240, 320, CV_16UC1, cv::Scalar(128));
  bad.v = cv::Mat(240, 320, CV_16UC1, cv::Scalar(128));
  CHECK_FALSE(finder.find(bad, regions));
}

TEST_CASE("the region list is reused without reallocation after the first frame") {
  const ColorSet colors = twoColors();
  const YuvFrame f = syntheticFrame({{100.0, 100.0, 18.0, colors.color(0).angle, 60.0}});
  RegionFinder finder(colors);
  std::vector<Region> regions;
  REQUIRE(finder.find(f, regions));
  const Region* data = regions.data();
  const std::size_t cap = regions.capacity();
  REQUIRE(finder.find(f, regions));
  CHECK(regions.data() == data);
  CHECK(regions.capacity() == cap);
}
