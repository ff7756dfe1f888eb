#include "devices/platform/map.hpp"

#include <doctest/doctest.h>

using namespace labseq::platform;
using labseq::Result;

namespace {
std::string parseError(const std::string& text) {
  auto m = Map::parse(text, "t.map");
  REQUIRE_FALSE(m.ok());
  return m.error().message;
}
}  // namespace

TEST_CASE("map parses obstacles, reflectors, stations with units") {
  auto m = Map::parse(
      "# lab\nradius 40cm\nobstacle bench 0 0 2 0 2 1 0 1   # rectangle\n"
      "reflector r1 3 3\nstation dock 1000mm 2.5 90deg\n",
      "t.map");
  REQUIRE(m.ok());
  CHECK(m->robotRadius() == doctest::Approx(0.4));
  REQUIRE(m->obstacles().size() == 1);
  CHECK(signedArea(m->obstacles()[0].polygon) > 0);
  REQUIRE(m->station("dock"));
  CHECK(m->station("dock")->pose.x == doctest::Approx(1.0));
  CHECK(m->station("dock")->pose.phi == doctest::Approx(M_PI / 2));
  CHECK(m->reflectors().at(0).position.y() == 3);
}

TEST_CASE("map parse errors name file:line and why") {
  CHECK(parseError("radius 0.4\n\nobstacle a 0 0 1 0\n").find("t.map:3: obstacle 'a' has 2 vertices") == 0);
  CHECK(parseError("radius 0.4\nobstacle bow 0 0 1 1 1 0 0 1\n").find("t.map:2: obstacle 'bow' is not a simple polygon") == 0);
  CHECK(parseError("radius 0.4\nreflector r 1 2\nreflector r 3 4\n").find("t.map:3: duplicate reflector name 'r' (first at t.map:2)") == 0);
  CHECK(parseError("radius 0.4\nstation s 1 x1 0\n").find("t.map:2: bad number 'x1'") == 0);
  CHECK(parseError("radius 0.4\nstation s 1 1 0\nstation s 2 2 0\n").find("t.map:3: duplicate station name 's' (first at t.map:2)") == 0);
  CHECK(parseError("radius 0.4\nobstacle a 0 0 1 0 1\n").find("t.map:2: odd number of coordinates") == 0);
  CHECK(parseError("radius 0.4\nwall 0 0\n").find("t.map:2: unknown keyword 'wall'") == 0);
  CHECK(parseError("radius -1\n").find("t.map:1: robot radius must be positive") == 0);
  CHECK(parseError("obstacle a 0 0 1 0 1 1\n").find("missing 'radius") != std::string::npos);
  CHECK(parseError("radius 0.4\nstation s 1 1 5furlong\n").find("t.map:2: bad number '5furlong'") == 0);
}

TEST_CASE("stations added programmatically detect conflicts and obstacles") {
  auto m = Map::parse("radius 0.4\nobstacle b 0 0 2 0 2 1 0 1\nstation fridge 3 3 0\n", "lab.map");
  REQUIRE(m.ok());
  CHECK(m->addStation("centrifuge", {4.2, 1.35, M_PI / 2}, "main.lsq:12").ok());
  const Result<> dup = m->addStation("fridge", {5, 5, 0}, "main.lsq:20");
  REQUIRE_FALSE(dup.ok());
  CHECK(dup.error().message ==
        "main.lsq:20: station 'fridge' (5.000 m, 5.000 m, 0.00 deg) conflicts with the one at lab.map:3 (3.000 m, 3.000 m, 0.00 deg)");
  CHECK(m->addStation("fridge", {3.0004, 3, 0}, "main.lsq:21").ok());  // the script repeats the map
  CHECK(m->stations().size() == 2);
  CHECK(m->station("fridge")->origin == "lab.map:3");
  const Result<> inside = m->addStation("bad", {1, 0.5, 0}, "main.lsq:30");
  REQUIRE_FALSE(inside.ok());
  CHECK(inside.error().message.find("inside obstacle 'b'") != std::string::npos);
}

TEST_CASE("shipped lab.map loads with the required stations") {
  auto m = Map::load("scripts/lab.map");
  REQUIRE_MESSAGE(m.ok(), (m.ok() ? "" : m.error().message));
  CHECK(m->reflectors().size() >= 12);
  for (const char* s : {"charger", "sampler", "pipette", "centrifuge", "cedex", "fridge", "scanner", "storage", "waste"})
    CHECK_MESSAGE(m->station(s) != nullptr, s);
}
