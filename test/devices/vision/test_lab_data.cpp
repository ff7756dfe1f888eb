#include <doctest/doctest.h>

#include "devices/vision/lab_data.hpp"
#include "test/devices/vision/support.hpp"

using namespace labseq::vision;
using labseq::Result;

TEST_CASE("the default lab describes every device the paper names") {
  const LabData& lab = test::defaultLab();
  for (const char* d : {"centrifuge", "cedex", "fridge", "pipette", "scanner", "sampler", "storage", "cedexstorage",
                        "barcodestorage"}) {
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
  CHECK(lab.similarity.normalisation == Normalisation::ImageMaxima);  // the paper's, `similarity maxima f=1.5`
  CHECK(lab.similarity.f == doctest::Approx(1.5));
}

TEST_CASE("the similarity line chooses the normalisation, and a bad one names the line") {
  Result<LabData> fixed = parseLabData("similarity fixed 64 32 f=3\ncolor blue 215deg\n", "labels.txt");
  REQUIRE(fixed);
  CHECK(fixed->similarity.normalisation == Normalisation::Fixed);
  CHECK(fixed->similarity.rxMax == doctest::Approx(64.0));
  CHECK(fixed->similarity.ryMax == doctest::Approx(32.0));
  REQUIRE(fixed->colorSet());
  CHECK(fixed->colorSet()->params().normalisation == Normalisation::Fixed);
  Result<LabData> none = parseLabData("color blue 215deg\n", "labels.txt");
  REQUIRE(none);
  CHECK(none->similarity.normalisation == Normalisation::ImageMaxima);
  const auto err = [](const char* text) {
    Result<LabData> r = parseLabData(text, "labels.txt");
    return r ? std::string() : r.error().message;
  };
  CHECK(err("color blue 215deg\nsimilarity fixed 64\n").find("labels.txt:2: expected 'similarity maxima") == 0);
  CHECK(err("similarity fixed 0 32\n").find("RXMAX, RYMAX > 0") != std::string::npos);
  CHECK(err("similarity maxima f=-1\n").find("f > 0") != std::string::npos);
  CHECK(err("similarity maxima\nsimilarity maxima\n").find("labels.txt:2: 'similarity' given twice") == 0);
  CHECK(err("similarity median\n").find("expected") != std::string::npos);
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
