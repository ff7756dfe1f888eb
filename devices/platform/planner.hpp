// Shortest paths for a disc robot: obstacles expanded by the robot radius, tangent graph, A*.
#pragma once

#include "devices/common/result.hpp"
#include "devices/platform/geometry.hpp"

#include <cstdint>
#include <string>
#include <vector>

namespace labseq::platform {

class Map;

struct Path {
  std::vector<Vec2> points;  // start, tangent-graph vertices..., goal
  double length = 0;
};

struct PlannerOptions {
  double maxArcStep = 30.0 * M_PI / 180.0;  // corner arcs approximated in steps of at most this
};

// Built once per map; plan() connects start and goal per query. Not thread-safe (query scratch).
class Planner {
 public:
  // obstacles: simple counter-clockwise polygons; names are used in error messages.
  static Planner build(const std::vector<Polygon>& obstacles, const std::vector<std::string>& names,
                       double radius, PlannerOptions options = {});
  static Planner build(const Map& map, PlannerOptions options = {});

  Result<Path> plan(const Vec2& start, const Vec2& goal) const;

  // Predicates on the expanded map (boundary contact counts as free).
  bool pointFree(const Vec2& p) const;
  bool segmentFree(const Vec2& a, const Vec2& b) const;
  // Name of the obstacle whose expansion contains p strictly, or empty.
  std::string obstacleAt(const Vec2& p) const;

  const std::vector<Polygon>& expanded() const { return pieces_; }
  // Tangent-graph vertices (expanded-polygon vertices not inside another expansion) and edges.
  const std::vector<Vec2>& vertices() const { return pos_; }
  std::vector<std::pair<int, int>> edges() const;
  double radius() const { return radius_; }

 private:
  struct HalfPlane {
    double nx, ny, c;  // inside: nx*x + ny*y < c
  };
  bool blocked(const Vec2& a, const Vec2& b, int skip1, int skip2) const;
  bool pieceBlocks(int piece, const Vec2& a, const Vec2& b) const;
  bool strictlyInside(int piece, const Vec2& p) const;
  bool tangent(int v, const Vec2& toward) const;
  void buildGrid();

  double radius_ = 0;
  std::vector<Polygon> pieces_;       // convex, counter-clockwise
  std::vector<int> pieceObstacle_;   // index into names_
  std::vector<std::string> names_;
  std::vector<Box> pieceBox_;
  std::vector<int> planeStart_;      // half-planes of piece k: [plane_start_[k], plane_start_[k+1])
  std::vector<HalfPlane> planes_;

  std::vector<Vec2> pos_, prev_, next_;  // graph vertices and their polygon neighbours
  std::vector<int> vpiece_;
  std::vector<int> adjStart_, adj_;     // CSR adjacency
  std::vector<double> adjLen_;

  // Uniform grid over the expanded pieces.
  Vec2 gridLo_{0, 0};
  double cell_ = 1;
  int gx_ = 1, gy_ = 1;
  std::vector<int> cellStart_, cellItems_;
  mutable std::vector<uint32_t> stamp_;
  mutable uint32_t stampNow_ = 0;

  // A* scratch.
  mutable std::vector<double> g_;
  mutable std::vector<int> parent_;
  mutable std::vector<uint8_t> closed_;
  mutable std::vector<std::pair<double, int>> heap_;
};

}  // namespace labseq::platform
