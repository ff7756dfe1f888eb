#include <doctest/doctest.h>

#include <cstdlib>
#include <fstream>
#include <sstream>

#include "devices/vision/default_lab.hpp"
#include "devices/vision/model.hpp"
#include "devices/vision/sim_camera.hpp"
#include "test/devices/vision/support.hpp"

using namespace labseq::vision;
using labseq::Result;

namespace {
std::string readFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}
}  // namespace

// LABSEQ_REGEN_MODELS=1 ./labseq_test_vision -tc="*regenerate*" rewrites scripts/models/*.model.
TEST_CASE("regenerate the shipped models when asked") {
  if (std::getenv("LABSEQ_REGEN_MODELS") == nullptr) {
    return;
  }
  REQUIRE(regenerateModels(test::defaultLab(), test::kModelDir));
}

TEST_CASE("the shipped models are exactly what teach produces from the simulated camera") {
  const LabData& lab = test::defaultLab();
  const ColorSet colors = test::defaultColors();
  REQUIRE(lab.devices.size() >= 7);
  for (const DeviceLayout& d : lab.devices) {
    CAPTURE(d.name);
    Result<Model> m = teachSimulated(lab, colors, d);
    REQUIRE(m);
    CHECK(m->points.size() == d.labels.size());
    CHECK(m->slots.size() == d.slots.size());
    CHECK(formatModel(*m) == readFile(test::kModelDir + "/" + d.name + ".model"));
  }
}

TEST_CASE("a model survives the text round trip") {
  const LabData& lab = test::defaultLab();
  Result<Model> m = teachSimulated(lab, test::defaultColors(), *lab.device("storage"));
  REQUIRE(m);
  Result<Model> back = parseModel(formatModel(*m), "mem");
  REQUIRE(back);
  CHECK(back->device == "storage");
  CHECK(back->width == 640);
  REQUIRE(back->points.size() == m->points.size());
  for (std::size_t i = 0; i < m->points.size(); ++i) {
    CHECK(back->points[i].color == m->points[i].color);
    CHECK(back->points[i].x == doctest::Approx(m->points[i].x).epsilon(1e-5));
    CHECK(back->points[i].y == doctest::Approx(m->points[i].y).epsilon(1e-5));
  }
  CHECK(back->slotColor == "green");
  CHECK(back->capColor == "red");
  CHECK(back->slots.size() == 6);
  CHECK(formatModel(*back) == formatModel(*m));
  // slots are in rack order: first row left to right
  CHECK(back->slots[0].x < back->slots[1].x);
  CHECK(back->slots[2].y < back->slots[3].y);
}

TEST_CASE("loadModels reads every model in the directory") {
  Result<std::vector<Model>> all = loadModels(test::kModelDir);
  REQUIRE(all);
  CHECK(all->size() == test::defaultLab().devices.size());
  CHECK_FALSE(loadModels("/nonexistent/dir"));
}

TEST_CASE("bad model files and models with fewer than two points are rejected") {
  CHECK_FALSE(parseModel("model a\nimage 640 480\npoint blue 1 2 3\n", "m"));
  const Result<Model> one = parseModel("model a\nimage 640 480\npoint blue 1 2 3\n", "m");
  CHECK(one.error().message.find("at least 2") != std::string::npos);
  CHECK_FALSE(parseModel("model a\nimage 640 480\npoint blue 1 x 3\npoint red 1 2 3\n", "m"));
  CHECK_FALSE(parseModel("model a\nimage 640 480\nfoo\npoint blue 1 2 3\npoint red 1 2 3\n", "m"));
  CHECK_FALSE(parseModel("point blue 1 2 3\npoint red 1 2 3\n", "m"));
  CHECK(parseModel("model a\nimage 640 480\npoint blue 1 2 3\npoint red 4 5 6\n", "m"));

  // teach refuses an image with a single label
  LabData lab = test::defaultLab();
  DeviceLayout single{"single", {lab.device("centrifuge")->labels[0]}, {}, {}, {}};
  lab.devices.push_back(single);
  SimCamera cam(lab, lab.devices.back());
  YuvFrame f;
  REQUIRE(cam.grab(f));
  const Result<Model> taught = teach(f, test::defaultColors(), "single");
  CHECK_FALSE(taught);
  CHECK(taught.error().message.find("at least 2") != std::string::npos);
  CHECK_FALSE(teach(YuvFrame{}, test::defaultColors(), "x"));
}
