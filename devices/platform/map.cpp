#include "devices/platform/map.hpp"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "devices/common/units.hpp"

namespace labseq::platform {
namespace {

using units::Dimension;

std::vector<std::string_view> split(std::string_view line) {
  std::vector<std::string_view> out;
  size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t' || line[i] == '\r')) ++i;
    size_t j = i;
    while (j < line.size() && line[j] != ' ' && line[j] != '\t' && line[j] != '\r') ++j;
    if (j > i) out.push_back(line.substr(i, j - i));
    i = j;
  }
  return out;
}

}  // namespace

Result<Map> Map::load(const std::string& path) {
  std::ifstream in(path);
  if (!in) return Error{ErrorCode::Io, "cannot open lab map '" + path + "'"};
  std::stringstream ss;
  ss << in.rdbuf();
  return parse(ss.str(), path);
}

Result<Map> Map::parse(std::string_view text, const std::string& filename) {
  Map map;
  bool haveRadius = false;
  int lineno = 0;
  size_t pos = 0;
  while (pos <= text.size()) {
    size_t eol = text.find('\n', pos);
    if (eol == std::string_view::npos) eol = text.size();
    std::string_view line = text.substr(pos, eol - pos);
    pos = eol + 1;
    ++lineno;
    if (const size_t hash = line.find('#'); hash != std::string_view::npos) line = line.substr(0, hash);
    const auto tok = split(line);
    if (tok.empty()) continue;
    const std::string where = filename + ":" + std::to_string(lineno);
    auto fail = [&](const std::string& why) { return Error{ErrorCode::Invalid, where + ": " + why}; };
    // Any unit of the table; a plain number is in metres or radians.
    std::string problem;
    auto number = [&](size_t i, Dimension d, double& out) { return units::parse(tok[i], d, units::Plain::InSI, out, problem); };
    auto badNumber = [&](size_t i) { return fail("bad number '" + std::string(tok[i]) + "': " + problem); };

    const std::string_view kw = tok[0];
    if (kw == "radius") {
      if (tok.size() != 2) return fail("expected 'radius <length>'");
      double r = 0;
      if (!number(1, Dimension::Length, r)) return badNumber(1);
      if (r <= 0) return fail("robot radius must be positive, got " + std::string(tok[1]));
      if (haveRadius) return fail("radius given twice");
      map.robotRadius_ = r;
      haveRadius = true;
    } else if (kw == "obstacle") {
      if (tok.size() < 2) return fail("expected 'obstacle <name> x1 y1 x2 y2 ...'");
      if ((tok.size() - 2) % 2 != 0) return fail("odd number of coordinates in obstacle '" + std::string(tok[1]) + "'");
      const size_t nv = (tok.size() - 2) / 2;
      if (nv < 3) return fail("obstacle '" + std::string(tok[1]) + "' has " + std::to_string(nv) + " vertices, needs at least 3");
      Polygon poly;
      for (size_t i = 2; i < tok.size(); i += 2) {
        double x = 0, y = 0;
        if (!number(i, Dimension::Length, x)) return badNumber(i);
        if (!number(i + 1, Dimension::Length, y)) return badNumber(i + 1);
        poly.emplace_back(x, y);
      }
      if (Result<> s = map.addObstacle(std::string(tok[1]), std::move(poly), where); !s) return s.error();
    } else if (kw == "reflector") {
      if (tok.size() != 4) return fail("expected 'reflector <name> <x> <y>'");
      double x = 0, y = 0;
      if (!number(2, Dimension::Length, x)) return badNumber(2);
      if (!number(3, Dimension::Length, y)) return badNumber(3);
      if (Result<> s = map.addReflector(std::string(tok[1]), {x, y}, where); !s) return s.error();
    } else if (kw == "station") {
      if (tok.size() != 5) return fail("expected 'station <name> <x> <y> <phi>'");
      Pose2 p;
      if (!number(2, Dimension::Length, p.x)) return badNumber(2);
      if (!number(3, Dimension::Length, p.y)) return badNumber(3);
      if (!number(4, Dimension::Angle, p.phi)) return badNumber(4);
      if (Result<> s = map.addStation(std::string(tok[1]), p, where, false); !s) return s.error();
    } else {
      return fail("unknown keyword '" + std::string(kw) + "' (expected radius, obstacle, reflector or station)");
    }
  }
  if (!haveRadius) return Error{ErrorCode::Invalid, filename + ": missing 'radius <length>' line"};
  return map;
}

Result<> Map::addObstacle(const std::string& name, Polygon polygon, const std::string& origin) {
  for (const Obstacle& o : obstacles_)
    if (o.name == name) return Error{ErrorCode::Invalid, origin + ": duplicate obstacle name '" + name + "' (first at " + o.origin + ")"};
  if (polygon.size() < 3)
    return Error{ErrorCode::Invalid, origin + ": obstacle '" + name + "' has " + std::to_string(polygon.size()) + " vertices, needs at least 3"};
  if (!isSimple(polygon))
    return Error{ErrorCode::Invalid, origin + ": obstacle '" + name + "' is not a simple polygon (edges cross or touch, or vertices repeat)"};
  obstacles_.push_back({name, ccw(std::move(polygon)), origin});
  return {};
}

Result<> Map::addReflector(const std::string& name, const Vec2& p, const std::string& origin) {
  for (const Reflector& r : reflectors_)
    if (r.name == name) return Error{ErrorCode::Invalid, origin + ": duplicate reflector name '" + name + "' (first at " + r.origin + ")"};
  reflectors_.push_back({name, p, origin});
  return {};
}

Result<> Map::addStation(const std::string& name, const Pose2& pose, const std::string& origin) {
  return addStation(name, pose, origin, true);
}

Result<> Map::addStation(const std::string& name, const Pose2& pose, const std::string& origin, bool allowSame) {
  auto describe = [](const Pose2& p) {
    char buf[96];
    std::snprintf(buf, sizeof buf, "(%.3f m, %.3f m, %.2f deg)", p.x, p.y, p.phi * 180.0 / M_PI);
    return std::string(buf);
  };
  for (const Station& s : stations_) {
    if (s.name != name) continue;
    const bool same = (s.pose.position() - pose.position()).norm() <= 1e-3 &&
                      std::abs(wrapAngle(s.pose.phi - pose.phi)) <= 1e-4;
    if (!allowSame) return Error{ErrorCode::Invalid, origin + ": duplicate station name '" + name + "' (first at " + s.origin + ")"};
    if (same) return {};  // a script repeating the map's station: consistent
    return Error{ErrorCode::Invalid, origin + ": station '" + name + "' " + describe(pose) + " conflicts with the one at " + s.origin +
                 " " + describe(s.pose)};
  }
  for (const Obstacle& o : obstacles_)
    if (pointInPolygon(pose.position(), o.polygon))
      return Error{ErrorCode::Invalid, origin + ": station '" + name + "' at " + describe(pose) + " lies inside obstacle '" + o.name + "'"};
  stations_.push_back({name, pose, origin});
  return {};
}

const Station* Map::station(std::string_view name) const {
  for (const Station& s : stations_)
    if (s.name == name) return &s;
  return nullptr;
}

std::vector<Polygon> Map::polygons() const {
  std::vector<Polygon> out;
  out.reserve(obstacles_.size());
  for (const Obstacle& o : obstacles_) out.push_back(o.polygon);
  return out;
}

}  // namespace labseq::platform
