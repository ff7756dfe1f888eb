#include <doctest/doctest.h>

#include "devices/vision/lab_data.hpp"
#include "test/devices/vision/support.hpp"

using namespace labseq::vision;
using labseq::Result;

TEST_CASE("the default lab describes every device the paper names") {
  const LabData& lab = test::defaultLab();
  for (const char* d : {"centrifuge", "cedex", "fridge", "pipette", "scanner", "sampler", "storage"}) {
    CAPTURE(d);
    const DeviceLayout* dev = lab.device(d);
    REQUIRE(dev != nullptr);
    CHECK(dev->labels.size() >= 3);
  }
  CHECK(lab.colorAngle("blue").value_or(0.0) == doctest::Approx(347.0 * 3.14159265358979 / 180.0));
  CHECK(lab.device("storage")->slots.size() == 6);
  CHECK(lab.device("storage")->slotColor == "green");
  CHECK(lab.device("centrifuge")->labels[2].z == doctest::Approx(0.003));
  REQUIRE(lab.colorSet());
}

TEST_CASE("label file errors name the line and what is wrong") {
  const auto err = [](const char* text) {
    Result<LabData> r = parseLabData(text, "labels.txt");
    return r ? std::string() : r.error().message;
  };
  CHECK(err("color blue 215deg\ndevice a\n  disc red 0mm 0mm 3mm\nend\n").find("labels.txt:3:") == 0);
  CHECK(err("color blue 215\n").find("ANGLEdeg") != std::string::npos);
  CHECK(err("color blue 215deg\ndevice a\n  disc blue 0 0mm 3mm\nend\n").find("mm") != std::string::npos);
  CHECK(err("color blue 215deg\ndevice a\nend\ndevice a\nend\n").find("twice") != std::string::npos);
  CHECK(err("color blue 215deg\ndevice a\n").find("no 'end'") != std::string::npos);
  CHECK(err("disc blue 0mm 0mm 3mm\n").find("outside") != std::string::npos);
  CHECK(err("color blue 215deg\ndevice a\n  disc blue 0mm 0mm 3mm z=2\nend\n").find("option") != std::string::npos);
  CHECK(err("color blue 215deg\ndevice a\n  disc blue 0mm 0mm 3mm z=2mm sat=40\nend\n").empty());
}
