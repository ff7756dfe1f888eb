#include "devices/platform/expand.hpp"
#include "devices/platform/map.hpp"
#include "devices/platform/planner.hpp"
#include "devices/platform/random_map.hpp"

#include <doctest/doctest.h>

#include <queue>

using namespace labseq::platform;

namespace {

// Distance from q to the polygon (0 inside).
double distanceTo(const Polygon& p, const Vec2& q) {
  if (pointInPolygon(q, p)) return 0;
  double d = 1e300;
  for (size_t i = 0; i < p.size(); ++i) d = std::min(d, pointSegmentDistance(q, p[i], p[(i + 1) % p.size()]));
  return d;
}

// Reference: visibility graph over ALL pairs of vertices (no tangency filter) and Dijkstra.
double bruteForceLength(const Planner& pl, const Vec2& s, const Vec2& g) {
  std::vector<Vec2> v = pl.vertices();
  v.push_back(s);
  v.push_back(g);
  const size_t n = v.size();
  std::vector<double> dist(n, 1e300);
  std::vector<bool> done(n, false);
  dist[n - 2] = 0;
  for (size_t it = 0; it < n; ++it) {
    size_t u = n;
    for (size_t i = 0; i < n; ++i)
      if (!done[i] && (u == n || dist[i] < dist[u])) u = i;
    if (u == n || dist[u] >= 1e300) break;
    done[u] = true;
    for (size_t w = 0; w < n; ++w)
      if (!done[w] && pl.segmentFree(v[u], v[w])) dist[w] = std::min(dist[w], dist[u] + (v[u] - v[w]).norm());
  }
  return dist[n - 1];
}

}  // namespace

TEST_CASE("expansion contains the Minkowski sum with the disc") {
  std::mt19937 rng(7);
  const double r = 0.4;
  for (const Polygon& raw : randomConvexPolygons(rng, 30, 10, 0.2, 1.0)) {
    const Polygon e = expandConvex(ccw(raw), r, 30 * M_PI / 180);
    REQUIRE(isConvex(e));
    // Every point of the Minkowski sum boundary (raw boundary offset by r in every direction)
    // must be inside or on the expanded polygon; no expanded vertex may be closer than r.
    for (const Vec2& v : raw)
      for (int k = 0; k < 360; ++k) {
        const Vec2 q = v + r * Vec2(std::cos(k * M_PI / 180), std::sin(k * M_PI / 180));
        CHECK((pointInPolygon(q, e) || distanceTo(e, q) < 1e-9));
      }
    for (const Vec2& v : e) CHECK(distanceTo(raw, v) >= r - 1e-9);
  }
}

TEST_CASE("non-convex obstacle expansion covers the disc sum") {
  const Polygon L = ccw({{0, 0}, {3, 0}, {3, 1}, {1, 1}, {1, 3}, {0, 3}});
  const auto pieces = expandObstacle(L, 0.3, 0.5);
  CHECK(pieces.size() > 1);
  for (const Vec2& v : L)
    for (int k = 0; k < 72; ++k) {
      const Vec2 q = v + 0.3 * Vec2(std::cos(k * M_PI / 36), std::sin(k * M_PI / 36));
      bool covered = false;
      for (const Polygon& p : pieces) covered = covered || pointInPolygon(q, p) || distanceTo(p, q) < 1e-9;
      CHECK(covered);
    }
}

TEST_CASE("planner is exactly shortest vs brute force on 120 random maps") {
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> u(0, 10);
  int compared = 0, unreachable = 0;
  for (int mapI = 0; mapI < 120; ++mapI) {
    const auto polys = randomConvexPolygons(rng, 6 + mapI % 10, 10, 0.2, 1.2);
    std::vector<std::string> names(polys.size(), "p");
    const double r = 0.25;
    const Planner pl = Planner::build(polys, names, r, {0.6});
    for (int q = 0; q < 3; ++q) {
      Vec2 s, g;
      do s = {u(rng), u(rng)}; while (!pl.pointFree(s));
      do g = {u(rng), u(rng)}; while (!pl.pointFree(g));
      const double ref = bruteForceLength(pl, s, g);
      auto path = pl.plan(s, g);
      if (ref >= 1e300) {
        CHECK_FALSE(path.ok());
        ++unreachable;
        continue;
      }
      REQUIRE_MESSAGE(path.ok(), path.error().message);
      CHECK(path->length == doctest::Approx(ref).epsilon(1e-9));
      CHECK((path->points.front() - s).norm() == 0);
      CHECK((path->points.back() - g).norm() == 0);
      // Independent of the planner's predicates: the disc never touches a raw obstacle.
      for (size_t i = 0; i + 1 < path->points.size(); ++i)
        for (int k = 0; k <= 50; ++k) {
          const Vec2 p = path->points[i] + (path->points[i + 1] - path->points[i]) * (k / 50.0);
          for (const Polygon& raw : polys) REQUIRE(distanceTo(raw, p) >= r - 1e-7);
        }
      ++compared;
    }
  }
  CHECK(compared >= 300);
  MESSAGE("compared " << compared << " queries, " << unreachable << " unreachable");
}

TEST_CASE("planner refuses goals inside obstacles and unreachable goals") {
  // A closed ring of four walls around (5, 5).
  const std::vector<Polygon> walls = {{{3, 3}, {7, 3}, {7, 3.2}, {3, 3.2}},
                                      {{3, 6.8}, {7, 6.8}, {7, 7}, {3, 7}},
                                      {{3, 3}, {3.2, 3}, {3.2, 7}, {3, 7}},
                                      {{6.8, 3}, {7, 3}, {7, 7}, {6.8, 7}}};
  const Planner pl = Planner::build(walls, {"south", "north", "west", "east"}, 0.3);
  auto inside = pl.plan({1, 1}, {5, 3.1});
  REQUIRE_FALSE(inside.ok());
  CHECK(inside.error().message.find("goal (5.000 m, 3.100 m) is inside obstacle 'south'") == 0);
  auto enclosed = pl.plan({1, 1}, {5, 5});
  REQUIRE_FALSE(enclosed.ok());
  CHECK(enclosed.error().message.find("unreachable") != std::string::npos);
  auto startBad = pl.plan({7.1, 5}, {1, 1});
  REQUIRE_FALSE(startBad.ok());
  CHECK(startBad.error().message.find("start") == 0);
  CHECK(pl.plan({1, 1}, {9, 9}).ok());
}
