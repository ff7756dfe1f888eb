// SVG picture of a planning scene like the paper's Fig. 3: obstacles and their expansion, the
// tangent graph, the planned path, driven trajectories (estimate and ground truth), reflectors
// and stations.
#pragma once

#include "platform/map.hpp"
#include "platform/planner.hpp"
#include "platform/result.hpp"

#include <string>
#include <vector>

namespace labseq::platform {

struct SvgScene {
  const Map* map = nullptr;          // obstacles, reflectors, stations
  const Planner* planner = nullptr;  // expanded obstacles and tangent graph
  bool tangent_graph = true;
  std::vector<Path> paths;
  std::vector<Pose2> truth, estimate;  // driven trajectories
  double pixels_per_metre = 100;
};

std::string render_svg(const SvgScene& scene);
Status write_svg(const std::string& file, const SvgScene& scene);

}  // namespace labseq::platform
