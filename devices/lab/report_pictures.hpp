#pragma once
// The SVG pictures of the dry-run report (devices/lab/report.hpp): the lab map with the platform's
// drives, each action's arm paths, the timeline and the vision snapshots with what the engine found.
#include <string>
#include <vector>

#include "devices/lab/sim_robot.hpp"
#include "devices/lab/world.hpp"

namespace labseq::platform {
class Planner;
}

namespace labseq::lab {

// Where a text of the picture lies (SVG px, top-left corner; the width estimated from its length).
struct TextBox {
  double x = 0, y = 0, w = 0, h = 0;
  std::string text;
};
bool overlap(const TextBox& a, const TextBox& b);

std::string escapeXml(const std::string& text);  // <, > and & as entities

struct MapPicture {
  std::string svg;
  double width = 0, height = 0;
  std::vector<TextBox> texts;  // station labels, legend entries and the scale's label, none overlapping
};

// The map's obstacles (and their expansion by the platform radius), reflectors and stations, the
// planned paths and the true and estimated trajectories, with a legend and a 1 m scale.
MapPicture mapPicture(const platform::Map& map, const platform::Planner* planner, const std::vector<PlatformRecord>& drives);

// The TCP paths of one action's arm motions, top view (x, y) and side view (x, z) in the arm base
// frame, scaled so that every path lies inside its panel, with a scale bar.
std::string armPicture(const std::vector<const ArmMotionRecord*>& motions);

// Gantt-like bars of the actions over simulated time.
std::string timelinePicture(const RunResult& run);

// A snapshot (href: the PNG, relative to the page) under an overlay of the regions the engine
// found (circles in their color), the wanted model's points where the match put them (white
// crosses) and the centred region or chosen slot (a ring).
std::string snapshotPicture(const Snapshot& snapshot, const std::string& href);

}  // namespace labseq::lab
