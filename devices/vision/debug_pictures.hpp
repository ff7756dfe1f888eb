// Debug pictures for a technician: why did a match fail? (`labseq vision IMAGE`)
#pragma once

#include <string>
#include <vector>

#include "devices/vision/engine.hpp"

namespace labseq::vision {

// Writes into `directory` (created if missing), each file prefixed with `prefix`:
//   <prefix>_sim_<color>.png  similarity image of each color (paper Fig. 7)
//   <prefix>_similarity.png   combined similarity: the best color per pixel (Fig. 8)
//   <prefix>_regions.png      luma with regions in their color, COG crosses and areas
//   <prefix>_match.png        best model overlaid: projected model points, assignments, LSE (Figs. 7, 8)
// Returns the paths written.
Result<std::vector<std::string>> writeDebugPictures(VisionEngine& engine, const YuvFrame& frame,
                                                    const std::string& directory, const std::string& prefix);

}  // namespace labseq::vision
