// SVG picture of a planning scene like the paper's Fig. 3: obstacles and their expansion, the
// tangent graph, the planned path, driven trajectories (estimate and ground truth), reflectors
// and stations.
#pragma once

#include "devices/common/result.hpp"
#include "devices/platform/map.hpp"
#include "devices/platform/planner.hpp"

#include <string>
#include <vector>

namespace labseq::platform {

struct SvgScene {
  const Map* map = nullptr;          // obstacles, reflectors, stations
  const Planner* planner = nullptr;  // expanded obstacles and tangent graph
  bool tangentGraph = true;
  std::vector<Path> paths;
  std::vector<Pose2> truth, estimate;  // driven trajectories
  double pixelsPerMetre = 100;
};

std::string renderSvg(const SvgScene& scene);
Result<> writeSvg(const std::string& file, const SvgScene& scene);

}  // namespace labseq::platform
