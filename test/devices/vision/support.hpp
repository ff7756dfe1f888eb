// Shared fixtures for the vision tests: the default lab from scripts/models (tests run in the source dir).
#pragma once

#include <string>

#include "devices/vision/engine.hpp"
#include "devices/vision/lab_data.hpp"

namespace labseq::vision::test {

inline const std::string kModelDir = "scripts/models";

inline const LabData& defaultLab() {
  static const LabData lab = [] {
    Result<LabData> l = loadLabData(kModelDir + "/labels.txt");
    return l ? *l : LabData{};
  }();
  return lab;
}

inline ColorSet defaultColors() {
  Result<ColorSet> c = defaultLab().colorSet();
  return c ? *c : ColorSet{};
}

}  // namespace labseq::vision::test
