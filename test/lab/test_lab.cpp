#include <doctest/doctest.h>

#include <iostream>

#include "lab/world.hpp"

using namespace labseq::lab;

TEST_CASE("the full SampleManagement dry run succeeds against the simulated lab") {
  World w;
  std::string why;
  REQUIRE_MESSAGE(w.load(why), why);
  RunResult r = w.run("SampleManagement");
  for (const auto& e : w.robot().events()) std::cout << e << "\n";
  INFO(r.error, " at ", r.where);
  CHECK(r.ok);
  std::cout << "sim " << r.simSeconds << " s, wall " << r.wallSeconds << " s\n" << w.robot().deviceSummary() << w.gate().describe() << "\n";
}
