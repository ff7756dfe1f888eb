#include "devices/platform/dry_run.hpp"
#include "devices/platform/svg.hpp"

#include <doctest/doctest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

using namespace labseq::platform;
using labseq::ActionStatus;

TEST_CASE("SVG shows obstacles, expansion, tangent graph, path and trajectories") {
  auto map = Map::load("scripts/lab.map");
  REQUIRE(map.ok());
  DryRun dr(*map);
  dr.place(map->station("charger")->pose);
  dr.step(0.01);
  REQUIRE(dr.platform.startMove("centrifuge"));
  SvgScene scene;
  scene.map = &*map;
  scene.planner = &dr.platform.planner();
  scene.paths.push_back(dr.platform.path());
  REQUIRE(dr.run(0.01, 120, &scene.truth, &scene.estimate) == ActionStatus::Succeeded);
  const std::string file = (std::filesystem::temp_directory_path() / "labseq_test_platform_lab.svg").string();
  REQUIRE(writeSvg(file, scene).ok());
  std::ifstream in(file);
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string svg = ss.str();
  std::remove(file.c_str());
  auto count = [&](const std::string& what) {
    size_t n = 0;
    for (size_t p = svg.find(what); p != std::string::npos; p = svg.find(what, p + 1)) ++n;
    return n;
  };
  CHECK(svg.rfind("<svg", 0) == 0);
  CHECK(count("<polygon") == map->obstacles().size() + dr.platform.planner().expanded().size());
  CHECK(count("<line") >= dr.platform.planner().edges().size());
  CHECK(count("<polyline") == 3);  // path, truth, estimate
  CHECK(svg.find(">centrifuge</text>") != std::string::npos);
  CHECK_FALSE(writeSvg("/nonexistent-dir/x.svg", scene).ok());
}
