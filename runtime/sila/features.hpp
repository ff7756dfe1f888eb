#pragma once
// The features labseq serves over SiLA 2: the FDLs built in (the standard's and labseq's, embedded
// by embed_fdls.py) and the one made at start from the script database (actions_feature.hpp).
#include <string>
#include <vector>

namespace labseq::sila {

struct FeatureText {
  std::string qualifiedId;  // originator/category/identifier/v<major>, e.g. org.silastandard/core/SiLAService/v1
  std::string fdl;          // the Feature Definition, XML
};

const std::vector<FeatureText>& builtinFeatures();

}  // namespace labseq::sila
