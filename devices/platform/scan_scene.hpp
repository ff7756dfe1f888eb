// What the simulated laser scanners see: the map's walls and benches as segments, the reflectors
// as small bright cylinders and the obstacles (people, carts) as discs. Owned by SimPlatform and
// shared by its scanners; the robot side never sees it.
#pragma once

#include "devices/platform/geometry.hpp"
#include "devices/platform/map.hpp"

#include <cstdint>
#include <vector>

namespace labseq::platform {

enum class Surface : uint8_t { None, Wall, Reflector, Obstacle };

struct ScanSceneConfig {
  double reflectorRadius = 0.02;  // m: 40 mm reflective cylinders (the map's positions sit 20 mm off the walls)
};

class ScanScene {
 public:
  static constexpr int kMaxDiscs = 16, kMaxExtraReflectors = 8;

  struct Segment {
    Vec2 a, b;
  };
  struct Circle {
    Vec2 c;
    double r = 0;
    Surface surface = Surface::None;
    bool used = false;
  };

  explicit ScanScene(const Map& map, ScanSceneConfig config = {});

  // A person or a trolley. Returns its id, or -1 when all kMaxDiscs are in use.
  int addObstacle(const Vec2& center, double radius);
  void removeObstacle(int id);
  // A shiny object (a strip of foil, a polished cart) as bright as a reflector; false when full.
  bool addSpuriousReflector(const Vec2& p);

  const std::vector<Segment>& segments() const { return segments_; }
  // Changes whenever an obstacle or a spurious reflector is added or removed (the scanners keep
  // their noise-free scan while it stays the same).
  uint64_t revision() const { return revision_; }
  // Reflectors (map and spurious) first, then obstacle discs; entries with used == false are empty.
  const std::vector<Circle>& circles() const { return circles_; }

 private:
  std::vector<Segment> segments_;
  std::vector<Circle> circles_;  // fixed size after construction: no allocation while running
  size_t firstExtra_ = 0, firstDisc_ = 0;
  uint64_t revision_ = 0;
};

}  // namespace labseq::platform
