#pragma once
// The HTML report of a dry run (labseq dryrun --report DIR): index.html with SVG pictures of the
// platform's paths on the map, the arm's motions per action, the vision snapshots and a timeline.
#include <string>

#include "devices/lab/world.hpp"

namespace labseq::lab {

// Creates DIR and DIR/snapshots (vision looks are written there during the run).
bool prepareReportDir(const std::string& dir, std::string& why);
bool writeReport(const std::string& dir, World& world, const RunResult& run, std::string& why);

}  // namespace labseq::lab
