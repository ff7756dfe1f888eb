// The lab map: static obstacles, retro-reflector landmarks, robot radius and named stations.
// File format: docs/platform.md ("Lab map format").
#pragma once

#include "devices/common/result.hpp"
#include "devices/platform/geometry.hpp"

#include <string>
#include <string_view>
#include <vector>

namespace labseq::platform {

struct Obstacle {
  std::string name;
  Polygon polygon;     // counter-clockwise, simple
  std::string origin;  // "file:line"
};

struct Reflector {
  std::string name;
  Vec2 position;
  std::string origin;
};

struct Station {
  std::string name;
  Pose2 pose;
  std::string origin;  // "file:line" of the map or of a script's device block
};

class Map {
 public:
  static Result<Map> load(const std::string& path);
  static Result<Map> parse(std::string_view text, const std::string& filename);

  // Adds a station (e.g. from a script's `station` line). The same name with the same pose (1 mm,
  // 0.006 deg) is accepted as a repetition; a different pose is a conflict naming both origins;
  // a pose inside an obstacle is refused.
  Result<> addStation(const std::string& name, const Pose2& pose, const std::string& origin);
  const Station* station(std::string_view name) const;

  double robotRadius() const { return robotRadius_; }
  void setRobotRadius(double r) { robotRadius_ = r; }
  const std::vector<Obstacle>& obstacles() const { return obstacles_; }
  const std::vector<Reflector>& reflectors() const { return reflectors_; }
  const std::vector<Station>& stations() const { return stations_; }
  std::vector<Polygon> polygons() const;

  Result<> addObstacle(const std::string& name, Polygon polygon, const std::string& origin);
  Result<> addReflector(const std::string& name, const Vec2& p, const std::string& origin);

 private:
  Result<> addStation(const std::string& name, const Pose2& pose, const std::string& origin, bool allowSame);

  double robotRadius_ = 0.4;
  std::vector<Obstacle> obstacles_;
  std::vector<Reflector> reflectors_;
  std::vector<Station> stations_;
};

}  // namespace labseq::platform
