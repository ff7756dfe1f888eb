#include <doctest/doctest.h>

#include <numbers>

#include "devices/vision/evaluation.hpp"
#include "test/devices/vision/support.hpp"

using namespace labseq::vision;

TEST_CASE("accuracy: every device, displacement and illumination is classified and centred") {
  VisionEngine engine(test::defaultColors());
  REQUIRE(engine.loadModels(test::kModelDir));
  AccuracyOptions o;  // +-2 cm per axis, +-10 deg, four illumination levels, 5 cases each
  const AccuracyReport r = evaluateAccuracy(test::defaultLab(), engine, o);
  for (const std::string& f : r.failures) {
    MESSAGE(f);
  }
  CHECK(r.cases == 5 * 4 * static_cast<int>(test::defaultLab().devices.size()));
  CHECK(r.classified == r.cases);
  CHECK(r.centred == r.cases);
  CHECK(percentile(r.translationError, 0.95) < 0.5e-3);
  CHECK(percentile(r.rotationError, 0.95) < 0.2 * std::numbers::pi / 180.0);
}

TEST_CASE("accuracy: a slightly tilted device (perspective the 2-d model ignores) is still classified and centred") {
  VisionEngine engine(test::defaultColors());
  REQUIRE(engine.loadModels(test::kModelDir));
  AccuracyOptions o;
  o.perDeviceAndLight = 2;
  o.maxTilt = 1.5 * std::numbers::pi / 180.0;
  o.seed = 11;
  const AccuracyReport r = evaluateAccuracy(test::defaultLab(), engine, o);
  for (const std::string& f : r.failures) {
    MESSAGE(f);
  }
  CHECK(r.classified == r.cases);
  CHECK(r.centred == r.cases);
  CHECK(percentile(r.translationError, 0.95) < 0.5e-3);
  CHECK(percentile(r.rotationError, 0.95) < 0.2 * std::numbers::pi / 180.0);
}
