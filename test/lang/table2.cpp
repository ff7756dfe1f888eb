#include "test/lang/table2.hpp"

#include <random>
#include <sstream>

namespace table2 {

namespace {

std::vector<std::pair<std::string, std::string>> parse(const std::string& list) {
  std::vector<std::pair<std::string, std::string>> out;
  std::stringstream ss(list);
  std::string item;
  while (std::getline(ss, item, ',')) {
    auto b = item.find_first_not_of(' ');
    item = item.substr(b);
    auto eq = item.find('=');
    out.push_back({item.substr(0, eq), item.substr(eq + 1)});
  }
  return out;
}

}  // namespace

const std::vector<Action>& actions() {
  static const std::vector<Action> all = [] {
    // name | REQUIRES | CHANGES, transcribed from Table II of the paper.
    const char* rows[] = {
        "UnparkCharger|holding=charger|holding=false",
        "PickCedexCedex|holding=false, gripper=empty|gripper=cedex",
        "PlaceCedexWaste|holding=false, gripper=cedex|gripper=empty",
        "PickTubeStorage|holding=false, gripper=empty|gripper=nunc, tubeempty=true, barcode=false",
        "HoldTubeSampler|holding=false, gripper=nunc, tubeempty=true|holding=sampler",
        "TakeTubeSampler|holding=sampler|holding=false, tubeempty=false",
        "HoldTubePipette|holding=false, gripper=nunc|holding=pipette",
        "TakeTubePipette|holding=pipette|holding=false",
        "LoadAndRunCentrifuge|holding=false, gripper=nunc, centrifugeloaded=false|gripper=empty, centrifugeloaded=true",
        "PickCedexStorage|holding=false, gripper=empty|gripper=cedex, tubeempty=true, barcode=false",
        "HoldCedexPipette|holding=false, gripper=cedex|holding=pipette",
        "TakeCedexPipette|holding=pipette|holding=false",
        "PlaceCedexCedex|holding=false, gripper=cedex|gripper=empty",
        "OpenFridge|holding=false, gripper=empty, fridge=closed|fridge=open",
        "StopAndUnloadCentrifuge|holding=false, gripper=empty, centrifugeloaded=true|gripper=nunc, centrifugeloaded=false",
        "PlaceTubeWaste|holding=false, gripper=nunc|gripper=empty",
        "PickTubeStorageBarcode|holding=false, gripper=empty|gripper=nunc, tubeempty=true, barcode=true",
        "HoldTubeScanner|holding=false, gripper=nunc, barcode=true|holding=scanner",
        "TakeTubeScanner|holding=scanner|holding=false",
        "PlaceTubeAndCloseFridge|holding=false, gripper=nunc, fridge=open|gripper=empty, fridge=closed",
        "ParkCharger|holding=false|holding=charger",
    };
    std::vector<Action> v;
    for (const char* row : rows) {
      std::string r = row;
      auto a = r.find('|'), b = r.find('|', a + 1);
      v.push_back({r.substr(0, a), parse(r.substr(a + 1, b - a - 1)), parse(r.substr(b + 1))});
    }
    return v;
  }();
  return all;
}

const std::vector<std::string>& sequence() {
  static const std::vector<std::string> s = {
      "UnparkCharger", "PickCedexCedex", "PlaceCedexWaste", "PickTubeStorage", "HoldTubeSampler", "TakeTubeSampler",
      "HoldTubePipette", "TakeTubePipette", "LoadAndRunCentrifuge", "PickCedexStorage", "HoldCedexPipette",
      "TakeCedexPipette", "PlaceCedexCedex", "OpenFridge", "StopAndUnloadCentrifuge", "HoldTubePipette",
      "TakeTubePipette", "PlaceTubeWaste", "PickTubeStorageBarcode", "HoldTubePipette", "TakeTubePipette",
      "HoldTubeScanner", "TakeTubeScanner", "PlaceTubeAndCloseFridge", "ParkCharger"};
  return s;
}

const std::map<std::string, std::string>& initial() {
  static const std::map<std::string, std::string> m = {{"holding", "charger"}, {"gripper", "empty"}, {"fridge", "closed"},
                                                       {"tubeempty", "true"},  {"centrifugeloaded", "false"}, {"barcode", "false"}};
  return m;
}

bool isReasonability(const std::string& a) { return a == "tubeempty" || a == "centrifugeloaded" || a == "barcode"; }

std::size_t firstFailure(const std::vector<std::string>& calls, std::string* attribute) {
  std::map<std::string, std::string> state = initial();
  for (std::size_t i = 0; i < calls.size(); ++i) {
    const Action* act = nullptr;
    for (const auto& a : actions())
      if (a.name == calls[i]) act = &a;
    for (const auto& [attr, value] : act->requires_)
      if (state[attr] != value) {
        if (attribute) *attribute = attr;
        return i + 1;
      }
    for (const auto& [attr, value] : act->changes) state[attr] = value;
  }
  return 0;
}

std::vector<std::vector<std::string>> mutations(std::size_t extraPairs) {
  const auto& base = sequence();
  std::vector<std::vector<std::string>> out{base};
  for (std::size_t i = 0; i < base.size(); ++i) {
    auto s = base;
    s.erase(s.begin() + static_cast<long>(i));
    out.push_back(s);
  }
  for (std::size_t i = 0; i + 1 < base.size(); ++i) {
    auto s = base;
    std::swap(s[i], s[i + 1]);
    out.push_back(s);
  }
  for (std::size_t i = 0; i < base.size(); ++i)
    for (const auto& a : actions())
      if (a.name != base[i]) {
        auto s = base;
        s[i] = a.name;
        out.push_back(s);
      }
  for (std::size_t i = 0; i <= base.size(); ++i)
    for (const auto& a : actions()) {
      auto s = base;
      s.insert(s.begin() + static_cast<long>(i), a.name);
      out.push_back(s);
    }
  std::mt19937 rng(20261212);
  for (std::size_t k = 0; k < extraPairs; ++k) {
    auto s = base;
    for (int twice = 0; twice < 2; ++twice) {
      std::size_t at = rng() % (s.size() + 1);
      s.insert(s.begin() + static_cast<long>(at), actions()[rng() % actions().size()].name);
    }
    out.push_back(s);
  }
  return out;
}

}  // namespace table2
