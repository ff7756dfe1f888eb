// Classification by the least-squares error (paper IV-B, Fig. 10): devices that share a color set
// are told apart only by how well their model fits.
#include <doctest/doctest.h>

#include <numbers>
#include <set>
#include <string>

#include "devices/vision/evaluation.hpp"
#include "devices/vision/sim_camera.hpp"
#include "test/devices/vision/support.hpp"

using namespace labseq::vision;
using labseq::Result;

namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

std::multiset<std::string> colorsOf(const DeviceLayout& d) {
  std::multiset<std::string> out;
  for (const LabelShape& l : d.labels) {
    out.insert(l.color);
  }
  return out;
}

}  // namespace

TEST_CASE("the three racks of Fig. 10 have a model each, with the same colors and different geometry") {
  const LabData& lab = test::defaultLab();
  const DeviceLayout* storage = lab.device("storage");
  const DeviceLayout* cedex = lab.device("cedexstorage");
  const DeviceLayout* barcode = lab.device("barcodestorage");
  REQUIRE(storage != nullptr);
  REQUIRE(cedex != nullptr);
  REQUIRE(barcode != nullptr);
  CHECK(colorsOf(*storage) == colorsOf(*cedex));
  CHECK(colorsOf(*storage) == colorsOf(*barcode));
  CHECK(cedex->slots[0].radius < storage->slots[0].radius);  // CEDEX tubes are thinner
  CHECK(std::abs(barcode->slots[1].x - barcode->slots[0].x) > std::abs(storage->slots[1].x - storage->slots[0].x));
  VisionEngine engine(test::defaultColors());
  REQUIRE(engine.loadModels(test::kModelDir));
  CHECK(engine.matcher().find("cedexstorage") >= 0);
  CHECK(engine.matcher().find("barcodestorage") >= 0);
}

TEST_CASE("between devices that share a color set the least-squares error decides") {
  VisionEngine engine(test::defaultColors());
  REQUIRE(engine.loadModels(test::kModelDir));
  const LabData& lab = test::defaultLab();
  for (const char* name : {"storage", "cedexstorage", "barcodestorage"}) {
    CAPTURE(name);
    SimCamera cam(lab, *lab.device(name), CameraModel{}, 21);
    cam.setDisplacement({0.006, -0.004, 5.0 * kDeg});
    cam.setSlotFull(1, true);
    YuvFrame f;
    REQUIRE(cam.grab(f));
    Result<Confirmation> c = engine.confirmModel(f, name);
    REQUIRE_MESSAGE(c, c.error().message);
    // every other rack has all its colors in the image: a complete assignment exists, and its
    // residual is what rejects it
    for (const DeviceMatch& m : engine.ranking()) {
      const std::string& other = engine.matcher().model(m.model).device;
      if (other == name || other.find("storage") == std::string::npos) {
        continue;
      }
      CAPTURE(other);
      CHECK(m.found);
      CHECK_FALSE(m.accepted);
      CHECK(m.fit.lse > engine.matcher().lseLimit(m.model));
      CHECK(m.fit.lse > 3.0 * c->lse);
    }
    CHECK(engine.ranking().front().model == engine.matcher().find(name));
    for (const char* wrong : {"storage", "cedexstorage", "barcodestorage"}) {
      if (std::string(wrong) != name) {
        Result<Confirmation> no = engine.confirmModel(f, wrong);
        REQUIRE_FALSE(no);
        CHECK(no.error().message.find("LSE") != std::string::npos);
      }
    }
  }
}

TEST_CASE("accuracy: devices sharing a color set are classified by the LSE under every illumination") {
  VisionEngine engine(test::defaultColors());
  REQUIRE(engine.loadModels(test::kModelDir));
  AccuracyOptions o;
  o.perDeviceAndLight = 3;
  o.seed = 17;
  o.devices = {"storage", "cedexstorage", "barcodestorage"};
  const AccuracyReport r = evaluateAccuracy(test::defaultLab(), engine, o);
  for (const std::string& f : r.failures) {
    MESSAGE(f);
  }
  CHECK(r.cases == 3 * 4 * 3);
  CHECK(r.classified == r.cases);
  CHECK(r.centred == r.cases);
}

TEST_CASE("a model's own LSE limit rejects a candidate the engine's limit would accept") {
  VisionEngine engine(test::defaultColors());
  Result<Model> m = loadModel(test::kModelDir + "/centrifuge.model");
  REQUIRE(m);
  m->lseLimit = 0.01;  // stricter than any real image can meet
  REQUIRE(engine.addModel(*m));
  const LabData& lab = test::defaultLab();
  SimCamera cam(lab, *lab.device("centrifuge"), CameraModel{}, 4);
  YuvFrame f;
  REQUIRE(cam.grab(f));
  Result<Confirmation> c = engine.confirmModel(f, "centrifuge");
  REQUIRE_FALSE(c);
  CHECK(c.error().message.find("above the limit 0.01 px") != std::string::npos);
  Result<Model> back = parseModel(formatModel(*m), "mem");
  REQUIRE(back);
  CHECK(back->lseLimit == doctest::Approx(0.01));
  CHECK_FALSE(parseModel("model a\nimage 640 480\npoint red 1 2 3\npoint red 4 5 6\nlselimit -1\n", "bad.model"));
}
