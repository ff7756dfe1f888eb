#include "devices/platform/scan_scene.hpp"

namespace labseq::platform {

ScanScene::ScanScene(const Map& map, ScanSceneConfig config) {
  for (const Obstacle& o : map.obstacles())
    for (size_t i = 0; i < o.polygon.size(); ++i) segments_.push_back({o.polygon[i], o.polygon[(i + 1) % o.polygon.size()]});
  for (const Reflector& r : map.reflectors()) circles_.push_back({r.position, config.reflectorRadius, Surface::Reflector, true});
  firstExtra_ = circles_.size();
  circles_.resize(firstExtra_ + kMaxExtraReflectors, {{0, 0}, config.reflectorRadius, Surface::Reflector, false});
  firstDisc_ = circles_.size();
  circles_.resize(firstDisc_ + kMaxDiscs, {{0, 0}, 0.0, Surface::Obstacle, false});
}

int ScanScene::addObstacle(const Vec2& center, double radius) {
  for (int i = 0; i < kMaxDiscs; ++i) {
    Circle& c = circles_[firstDisc_ + static_cast<size_t>(i)];
    if (c.used) continue;
    c.c = center;
    c.r = radius;
    c.used = true;
    ++revision_;
    return i;
  }
  return -1;
}

void ScanScene::removeObstacle(int id) {
  if (id >= 0 && id < kMaxDiscs) {
    circles_[firstDisc_ + static_cast<size_t>(id)].used = false;
    ++revision_;
  }
}

bool ScanScene::addSpuriousReflector(const Vec2& p) {
  for (size_t i = firstExtra_; i < firstDisc_; ++i)
    if (!circles_[i].used) {
      circles_[i].c = p;
      circles_[i].used = true;
      ++revision_;
      return true;
    }
  return false;
}

}  // namespace labseq::platform
