#include <doctest/doctest.h>

#include <cmath>
#include <random>

#include "devices/vision/match.hpp"
#include "test/devices/vision/support.hpp"

using namespace labseq::vision;
using labseq::Result;

namespace {

Model triangleModel() {
  Model m;
  m.device = "tri";
  m.width = 640;
  m.height = 480;
  m.points = {{"blue", 250.0, 200.0, 500.0}, {"blue", 420.0, 260.0, 500.0}, {"red", 300.0, 320.0, 500.0},
              {"yellow", 380.0, 180.0, 500.0}};
  return m;
}

// Regions at the model points moved by (theta, tx, ty) about the principal point, in a shuffled order.
std::vector<Region> moved(const Model& m, const ColorSet& colors, const CameraModel& cam, double theta, double tx,
                          double ty, double noise, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> n(0.0, noise);
  std::vector<Region> out;
  for (const ModelPoint& p : m.points) {
    const double x = p.x - cam.cx;
    const double y = p.y - cam.cy;
    Region r;
    r.color = colors.find(p.color);
    r.x = std::cos(theta) * x - std::sin(theta) * y + tx + cam.cx + (noise > 0 ? n(rng) : 0.0);
    r.y = std::sin(theta) * x + std::cos(theta) * y + ty + cam.cy + (noise > 0 ? n(rng) : 0.0);
    r.area = p.area;
    out.push_back(r);
  }
  std::reverse(out.begin(), out.end());
  return out;
}

}  // namespace

TEST_CASE("matching recovers a known displacement exactly from exact points") {
  const ColorSet colors = test::defaultColors();
  const CameraModel cam;
  Matcher matcher(colors, cam);
  const Model m = triangleModel();
  REQUIRE(matcher.addModel(m));
  const DeviceMatch r = matcher.match(0, moved(m, colors, cam, 0.15, 23.0, -41.5, 0.0, 1));
  REQUIRE(r.found);
  CHECK(r.fit.theta == doctest::Approx(0.15).epsilon(1e-9));
  CHECK(r.fit.tx == doctest::Approx(23.0).epsilon(1e-9));
  CHECK(r.fit.ty == doctest::Approx(-41.5).epsilon(1e-9));
  CHECK(r.fit.lse < 1e-9);
  // the two blue regions were presented in swapped order: the assignment must have swapped them back
  CHECK(r.assignment[0] == 3);
  CHECK(r.assignment[1] == 2);
}

TEST_CASE("with noisy points the least-squares fit stays close and the LSE reflects the noise") {
  const ColorSet colors = test::defaultColors();
  const CameraModel cam;
  Matcher matcher(colors, cam);
  const Model m = triangleModel();
  REQUIRE(matcher.addModel(m));
  const DeviceMatch r = matcher.match(0, moved(m, colors, cam, -0.1, -30.0, 12.0, 0.5, 3));
  REQUIRE(r.found);
  CHECK(r.fit.theta == doctest::Approx(-0.1).epsilon(0.05));
  CHECK(std::abs(r.fit.tx + 30.0) < 1.0);
  CHECK(r.fit.lse > 0.05);
  CHECK(r.fit.lse < 1.5);
}

TEST_CASE("a missing color, too large a rotation and degenerate models are rejected") {
  const ColorSet colors = test::defaultColors();
  const CameraModel cam;
  Matcher matcher(colors, cam);
  const Model m = triangleModel();
  REQUIRE(matcher.addModel(m));
  std::vector<Region> regions = moved(m, colors, cam, 0.0, 0.0, 0.0, 0.0, 1);
  regions.erase(regions.begin());  // drop the yellow one
  const DeviceMatch r = matcher.match(0, regions);
  CHECK_FALSE(r.found);
  CHECK(r.missingColor == colors.find("yellow"));

  CHECK_FALSE(matcher.match(0, moved(m, colors, cam, 1.2, 0.0, 0.0, 0.0, 1)).found);  // 69 deg

  Model one = m;
  one.device = "one";
  one.points.resize(1);
  const Result<> s1 = matcher.addModel(one);
  CHECK_FALSE(s1);
  CHECK(s1.error().message.find("at least 2") != std::string::npos);
  Model same = m;
  same.device = "same";
  for (auto& p : same.points) {
    p.x = 100.0;
    p.y = 100.0;
  }
  CHECK_FALSE(matcher.addModel(same));
  Model unknown = m;
  unknown.device = "unknown";
  unknown.points[0].color = "purple";
  CHECK_FALSE(matcher.addModel(unknown));
  CHECK_FALSE(matcher.addModel(m));  // twice
}

TEST_CASE("classify ranks the model that fits first") {
  const ColorSet colors = test::defaultColors();
  const CameraModel cam;
  Matcher matcher(colors, cam);
  const Model m = triangleModel();
  Model other = m;
  other.device = "other";
  other.points[2].x += 40.0;
  REQUIRE(matcher.addModel(other));
  REQUIRE(matcher.addModel(m));
  const auto& rank = matcher.classify(moved(m, colors, cam, 0.05, 5.0, 5.0, 0.0, 1));
  REQUIRE(rank.size() == 2);
  CHECK(matcher.model(rank[0].model).device == "tri");
  CHECK(rank[1].fit.lse > 5.0);
}
