// The text formats agree on units: for every unit of the table, a .seq quantity (through the front
// end), a device-block property (lab::parseQuantity), a lab map line (platform::Map::parse) and a
// vision lab-data line (vision::parseLabData) accept it where its dimension is wanted, with the same
// value in SI, and refuse it where another dimension is wanted. The map and the vision lab data have
// lengths and angles only. The one exception is the .seq language, whose units the language contract
// fixes (../shared/LANGUAGE.md): `min` is not one of them (docs/language.md).
#include <doctest/doctest.h>

#include <string>

#include "devices/common/units.hpp"
#include "devices/lab/quantity.hpp"
#include "devices/platform/map.hpp"
#include "devices/vision/lab_data.hpp"
#include "test/lang/lint_helper.hpp"

using labseq::units::Dimension;
using labseq::units::kUnits;
using labseq::units::Unit;

namespace {

// A function F that uses the quantity `q` where a quantity of dimension `d` is wanted. A torque
// has no parameter kind: it goes to an fmove clause.
std::string seqScript(Dimension d, const std::string& q) {
  switch (d) {
    case Dimension::Length: return "function G(x: length)\nend\nfunction F\n  call G " + q + "\nend\n";
    case Dimension::Angle: return "function G(x: angle)\nend\nfunction F\n  call G " + q + "\nend\n";
    case Dimension::Time: return "function F\n  wait " + q + "\nend\n";
    case Dimension::Force: return "function G(x: force)\nend\nfunction F\n  call G " + q + "\nend\n";
    case Dimension::Torque: return "function F\n  fmove [ABORT,t=" + q + "] centrifuge\nend\n";
    case Dimension::None: break;
  }
  return "function F\n  pushspeed " + q + "\n  popspeed\nend\n";
}

// The .seq front end on seqScript(), next to the declarations the front end's tests use.
struct SeqResult {
  bool ok = false;        // no error
  bool hasValue = false;  // the compiled F holds `value` among its number constants
  std::string diags;      // the diagnostics' text
};

SeqResult lintSeq(Dimension d, const std::string& q, double value) {
  labseq::test::TempDir dir;
  dir.write("decl.seq", labseq::test::kDecls);
  dir.write("t.seq", seqScript(d, q));
  labseq::Database db({dir.path()}, labseq::test::standardTable());
  SeqResult r;
  r.ok = db.refresh() && db.diagnostics().errorCount() == 0;
  r.diags = labseq::test::stripDir(labseq::test::formatDiags(db), dir.path());
  if (r.ok) {
    const auto program = db.program();
    const auto& f = program->functions.at(static_cast<std::size_t>(program->findFunction("F")));
    for (double n : f->numbers) r.hasValue = r.hasValue || n == value;
  }
  return r;
}

// A lab map line where a length (x of a station) or an angle (its heading) is wanted.
std::string mapText(Dimension d, const std::string& q) {
  return d == Dimension::Angle ? "radius 0.4\nstation s 1 1 " + q + "\n" : "radius 0.4\nstation s " + q + " 1 0\n";
}

// A vision lab-data line where a length (a slot's x) or an angle (a color's) is wanted.
std::string labDataText(Dimension d, const std::string& q) {
  return d == Dimension::Angle ? "color blue " + q + "\n" : "color blue 215deg\ndevice a\n  slot " + q + " 0mm 1mm\nend\n";
}

}  // namespace

TEST_CASE("every unit of the table is accepted by every format for its dimension, with one value") {
  for (const Unit& u : kUnits) {
    const std::string q = "2.5" + std::string(u.suffix);
    const double si = 2.5 * u.toSI;
    CAPTURE(q);

    const SeqResult seq = lintSeq(u.dim, q, si);
    CHECK_MESSAGE(seq.ok, seq.diags);
    CHECK((seq.hasValue || u.dim == Dimension::Torque));  // an fmove clause's limit is not a number constant

    double property = 0;
    std::string why;
    CHECK_MESSAGE(labseq::lab::parseQuantity(q + "  # a comment", u.dim, property, why), why);
    CHECK(property == si);

    if (u.dim == Dimension::Length || u.dim == Dimension::Angle) {
      auto map = labseq::platform::Map::parse(mapText(u.dim, q), "t.map");
      REQUIRE_MESSAGE(map.ok(), (map.ok() ? "" : map.error().message));
      const auto& pose = map->station("s")->pose;
      CHECK((u.dim == Dimension::Angle ? pose.phi : pose.x) == si);

      auto labData = labseq::vision::parseLabData(labDataText(u.dim, q), "labels.txt");
      REQUIRE_MESSAGE(labData.ok(), (labData.ok() ? "" : labData.error().message));
      CHECK((u.dim == Dimension::Angle ? *labData->colorAngle("blue") : labData->device("a")->slots.at(0).x) == si);
    }
  }
}

TEST_CASE("every format refuses a unit of another dimension, saying where and why") {
  for (const Unit& u : kUnits) {
    const std::string q = "2.5" + std::string(u.suffix);
    CAPTURE(q);
    const Dimension other = u.dim == Dimension::Length ? Dimension::Angle : Dimension::Length;
    const std::string why = std::string(u.dim == Dimension::Angle ? "an " : "a ") + labseq::units::dimensionName(u.dim) +
                            " where " + (other == Dimension::Angle ? "an " : "a ") + labseq::units::dimensionName(other) +
                            " is wanted";

    const SeqResult seq = lintSeq(other, q, 0);
    CHECK_FALSE(seq.ok);
    CHECK(seq.diags.find("[E-unit]") != std::string::npos);

    double property = 0;
    std::string propertyWhy;
    CHECK_FALSE(labseq::lab::parseQuantity(q, other, property, propertyWhy));
    CHECK(propertyWhy == "'" + q + "': " + why);

    auto map = labseq::platform::Map::parse(mapText(other, q), "t.map");
    REQUIRE_FALSE(map.ok());
    CHECK(map.error().message == "t.map:2: bad number '" + q + "': " + why);

    auto labData = labseq::vision::parseLabData(labDataText(other, q), "labels.txt");
    REQUIRE_FALSE(labData.ok());
    CHECK(labData.error().message.find("labels.txt:") == 0);
    CHECK(labData.error().message.find("'" + q + "': " + why) != std::string::npos);
  }
}

TEST_CASE("new acceptances: any unit of a dimension, in every format") {
  // The vision lab data took only mm and deg.
  auto labData = labseq::vision::parseLabData(
      "color blue 0.5rad\ndevice a\n  disc blue 1.25cm 0.01m 3mm z=0.2cm\n  slot 1cm 2cm 0.004m\nend\n", "labels.txt");
  REQUIRE_MESSAGE(labData.ok(), (labData.ok() ? "" : labData.error().message));
  CHECK(*labData->colorAngle("blue") == 0.5);
  const auto& disc = labData->device("a")->labels.at(0);
  CHECK(disc.x == doctest::Approx(0.0125));
  CHECK(disc.y == doctest::Approx(0.01));
  CHECK(disc.z == doctest::Approx(0.002));
  CHECK(labData->device("a")->slots.at(0).radius == doctest::Approx(0.004));
  // Device-block properties had no torque.
  double torque = 0;
  std::string why;
  CHECK(labseq::lab::parseQuantity("2Nm", Dimension::Torque, torque, why));
  CHECK(torque == 2.0);
  // A plain number keeps each format's rule: metres in the map, refused in the lab data, only 0 in
  // a device block.
  auto map = labseq::platform::Map::parse("radius 40cm\nstation s 1.5 2 90deg\n", "t.map");
  REQUIRE(map.ok());
  CHECK(map->station("s")->pose.x == 1.5);
  CHECK(labseq::vision::parseLabData("color blue 1.5\n", "labels.txt").error().message ==
        "labels.txt:1: expected 'color NAME ANGLEdeg': '1.5': needs a unit: an angle is wanted (deg rad)");
  CHECK_FALSE(labseq::lab::parseQuantity("240", Dimension::Time, torque, why));
  CHECK(why == "'240': needs a unit: a time is wanted (s ms min)");
  CHECK(labseq::lab::parseQuantity("0", Dimension::Time, torque, why));
}

TEST_CASE("errors name the word and why, as docs/platform.md, docs/vision.md and docs/lab.md show") {
  auto map = labseq::platform::Map::parse("radius 0.4\nstation s 1 1 5furlong\n", "t.map");
  REQUIRE_FALSE(map.ok());
  CHECK(map.error().message == "t.map:2: bad number '5furlong': unknown unit 'furlong' (known: m cm mm deg rad s ms min N Nm)");
  map = labseq::platform::Map::parse("radius 0.4\nstation s 90deg 1 0\n", "t.map");
  REQUIRE_FALSE(map.ok());
  CHECK(map.error().message == "t.map:2: bad number '90deg': an angle where a length is wanted");

  auto labData = labseq::vision::parseLabData("color blue 215deg\ndevice a\n  slot 1mm 2mm 4\nend\n", "labels.txt");
  REQUIRE_FALSE(labData.ok());
  CHECK(labData.error().message == "labels.txt:3: expected 'slot Xmm Ymm RADIUSmm': '4': needs a unit: a length is wanted (m cm mm)");

  double runtime = 0;
  std::string why;
  CHECK_FALSE(labseq::lab::parseQuantity("150", Dimension::Time, runtime, why));
  CHECK(why == "'150': needs a unit: a time is wanted (s ms min)");
  CHECK(labseq::lab::parseQuantity("2min", Dimension::Time, runtime, why));
  CHECK(runtime == 120.0);
}
