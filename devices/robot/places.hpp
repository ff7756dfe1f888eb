#pragma once
// Where a device holds tubes, from the scripts' device block and the vision models' layout (docs/lab.md,
// "Devices"): a rack's slots in its model's order, a fridge's `slotN` frames, the one `grip` of a
// sampler (holder), centrifuge (cage) or CEDEX (disk). The robot's inventory and the simulated
// lab's physics both take their places from here, so a place index means the same to both.
#include <Eigen/Geometry>
#include <string>
#include <string_view>
#include <vector>

#include "runtime/vm/bytecode.hpp"

namespace labseq::vision {
struct LabData;
}

namespace labseq::robot {

struct PlaceSpec {
  std::string name;                                        // "slot1", "cage", ...
  Eigen::Isometry3d grip = Eigen::Isometry3d::Identity();  // the tool pose gripping a tube standing there (device frame)
};

// A device line's value ("kind rack" -> "rack"), empty if the block has none.
std::string_view deviceProperty(const vm::Device& d, std::string_view key);
// The vision model of a device: its `model` line, else its name.
std::string deviceModel(const vm::Device& d);

// The places of `d` (none for a device that holds no tubes). False with why when the block lacks
// what its kind needs (a rack whose model has no slots in modelDir, a grip frame).
bool devicePlaces(const vm::Device& d, const vision::LabData& lab, const std::string& modelDir, std::vector<PlaceSpec>& out,
                  std::string& why);

}  // namespace labseq::robot
