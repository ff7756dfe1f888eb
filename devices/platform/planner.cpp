#include "devices/platform/planner.hpp"

#include "devices/platform/expand.hpp"
#include "devices/platform/map.hpp"

#include <algorithm>
#include <cmath>

namespace labseq::platform {
namespace {
constexpr double kEps = 1e-9;  // metres: contact within this counts as touching, not entering
}

Planner Planner::build(const Map& map, PlannerOptions options) {
  std::vector<std::string> names;
  for (const Obstacle& o : map.obstacles()) names.push_back(o.name);
  return build(map.polygons(), names, map.robotRadius(), options);
}

Planner Planner::build(const std::vector<Polygon>& obstacles, const std::vector<std::string>& names,
                       double radius, PlannerOptions options) {
  Planner pl;
  pl.radius_ = radius;
  pl.names_ = names;
  for (size_t i = names.size(); i < obstacles.size(); ++i) pl.names_.push_back("obstacle " + std::to_string(i));
  for (size_t i = 0; i < obstacles.size(); ++i)
    for (Polygon& piece : expandObstacle(obstacles[i], radius, options.maxArcStep)) {
      pl.pieces_.push_back(std::move(piece));
      pl.pieceObstacle_.push_back(static_cast<int>(i));
    }
  for (const Polygon& p : pl.pieces_) {
    pl.pieceBox_.push_back(boundingBox(p));
    pl.planeStart_.push_back(static_cast<int>(pl.planes_.size()));
    for (size_t i = 0, n = p.size(); i < n; ++i) {
      const Vec2 d = p[(i + 1) % n] - p[i];
      const double len = d.norm();
      if (len < 1e-15) continue;
      const Vec2 nrm(d.y() / len, -d.x() / len);
      pl.planes_.push_back({nrm.x(), nrm.y(), nrm.dot(p[i])});
    }
  }
  pl.planeStart_.push_back(static_cast<int>(pl.planes_.size()));
  pl.buildGrid();

  // Graph vertices: expanded vertices that no other expansion contains.
  for (size_t k = 0; k < pl.pieces_.size(); ++k) {
    const Polygon& p = pl.pieces_[k];
    for (size_t i = 0, n = p.size(); i < n; ++i) {
      bool covered = false;
      for (size_t j = 0; j < pl.pieces_.size() && !covered; ++j)
        covered = j != k && pl.strictlyInside(static_cast<int>(j), p[i]);
      if (covered) continue;
      pl.pos_.push_back(p[i]);
      pl.prev_.push_back(p[(i + n - 1) % n]);
      pl.next_.push_back(p[(i + 1) % n]);
      pl.vpiece_.push_back(static_cast<int>(k));
    }
  }

  // Tangent graph: bitangent pairs whose segment enters no expansion.
  const int n = static_cast<int>(pl.pos_.size());
  std::vector<std::vector<std::pair<int, double>>> adj(static_cast<size_t>(n));
  for (int i = 0; i < n; ++i)
    for (int j = i + 1; j < n; ++j) {
      if (!pl.tangent(i, pl.pos_[j]) || !pl.tangent(j, pl.pos_[i])) continue;
      if (pl.blocked(pl.pos_[i], pl.pos_[j], pl.vpiece_[i], pl.vpiece_[j])) continue;
      const double len = (pl.pos_[i] - pl.pos_[j]).norm();
      adj[static_cast<size_t>(i)].push_back({j, len});
      adj[static_cast<size_t>(j)].push_back({i, len});
    }
  for (const auto& list : adj) {
    pl.adjStart_.push_back(static_cast<int>(pl.adj_.size()));
    for (const auto& [j, len] : list) {
      pl.adj_.push_back(j);
      pl.adjLen_.push_back(len);
    }
  }
  pl.adjStart_.push_back(static_cast<int>(pl.adj_.size()));
  pl.g_.resize(static_cast<size_t>(n + 2));
  pl.parent_.resize(static_cast<size_t>(n + 2));
  pl.closed_.resize(static_cast<size_t>(n + 2));
  pl.heap_.reserve(static_cast<size_t>(n) * 4 + 16);
  return pl;
}

void Planner::buildGrid() {
  Box all;
  for (const Box& b : pieceBox_) {
    all.add(b.lo);
    all.add(b.hi);
  }
  if (pieces_.empty()) {
    all.add({0, 0});
    all.add({1, 1});
  }
  const Vec2 ext = (all.hi - all.lo).cwiseMax(Vec2(1e-6, 1e-6));
  // About two cells per piece keeps the lists short without making long segments walk far.
  cell_ = std::sqrt(ext.x() * ext.y() / std::max<double>(2.0 * static_cast<double>(pieces_.size()), 1.0));
  cell_ = std::max({cell_, ext.x() / 256.0, ext.y() / 256.0});
  gridLo_ = all.lo;
  gx_ = std::max(1, static_cast<int>(std::ceil(ext.x() / cell_)));
  gy_ = std::max(1, static_cast<int>(std::ceil(ext.y() / cell_)));
  std::vector<std::vector<int>> cells(static_cast<size_t>(gx_ * gy_));
  for (size_t k = 0; k < pieces_.size(); ++k) {
    const Box& b = pieceBox_[k];
    const int x0 = std::clamp(static_cast<int>((b.lo.x() - gridLo_.x()) / cell_), 0, gx_ - 1);
    const int x1 = std::clamp(static_cast<int>((b.hi.x() - gridLo_.x()) / cell_), 0, gx_ - 1);
    const int y0 = std::clamp(static_cast<int>((b.lo.y() - gridLo_.y()) / cell_), 0, gy_ - 1);
    const int y1 = std::clamp(static_cast<int>((b.hi.y() - gridLo_.y()) / cell_), 0, gy_ - 1);
    for (int y = y0; y <= y1; ++y)
      for (int x = x0; x <= x1; ++x) cells[static_cast<size_t>(y * gx_ + x)].push_back(static_cast<int>(k));
  }
  for (const auto& c : cells) {
    cellStart_.push_back(static_cast<int>(cellItems_.size()));
    cellItems_.insert(cellItems_.end(), c.begin(), c.end());
  }
  cellStart_.push_back(static_cast<int>(cellItems_.size()));
  stamp_.assign(pieces_.size(), 0);
}

bool Planner::strictlyInside(int piece, const Vec2& p) const {
  for (int h = planeStart_[static_cast<size_t>(piece)]; h < planeStart_[static_cast<size_t>(piece) + 1]; ++h) {
    const HalfPlane& hp = planes_[static_cast<size_t>(h)];
    if (hp.nx * p.x() + hp.ny * p.y() - hp.c >= -kEps) return false;
  }
  return true;
}

// Cyrus-Beck: does the segment contain a sub-interval strictly inside the convex piece?
bool Planner::pieceBlocks(int piece, const Vec2& a, const Vec2& b) const {
  double t0 = 0, t1 = 1;
  for (int h = planeStart_[static_cast<size_t>(piece)]; h < planeStart_[static_cast<size_t>(piece) + 1]; ++h) {
    const HalfPlane& hp = planes_[static_cast<size_t>(h)];
    const double da = hp.nx * a.x() + hp.ny * a.y() - hp.c + kEps;
    const double db = hp.nx * b.x() + hp.ny * b.y() - hp.c + kEps;
    if (da >= 0 && db >= 0) return false;
    if (da < 0 && db < 0) continue;
    const double t = da / (da - db);
    if (da >= 0) t0 = std::max(t0, t);
    else t1 = std::min(t1, t);
    if (t1 - t0 <= 1e-12) return false;
  }
  return true;
}

bool Planner::blocked(const Vec2& a, const Vec2& b, int skip1, int skip2) const {
  // Clip the segment to the grid (all pieces lie inside it), then walk the cells it crosses.
  const Vec2 d = b - a;
  double t0 = 0, t1 = 1;
  const Vec2 hi = gridLo_ + cell_ * Vec2(gx_, gy_);
  for (int ax = 0; ax < 2; ++ax) {
    if (std::abs(d[ax]) < 1e-300) {
      if (a[ax] < gridLo_[ax] || a[ax] > hi[ax]) return false;
      continue;
    }
    double ta = (gridLo_[ax] - a[ax]) / d[ax], tb = (hi[ax] - a[ax]) / d[ax];
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
  }
  if (t0 > t1) return false;
  ++stampNow_;
  if (stampNow_ == 0) {
    std::fill(stamp_.begin(), stamp_.end(), 0);
    stampNow_ = 1;
  }
  const Vec2 p = a + t0 * d;
  int cx = std::clamp(static_cast<int>((p.x() - gridLo_.x()) / cell_), 0, gx_ - 1);
  int cy = std::clamp(static_cast<int>((p.y() - gridLo_.y()) / cell_), 0, gy_ - 1);
  const Vec2 q = a + t1 * d;
  const int ex = std::clamp(static_cast<int>((q.x() - gridLo_.x()) / cell_), 0, gx_ - 1);
  const int ey = std::clamp(static_cast<int>((q.y() - gridLo_.y()) / cell_), 0, gy_ - 1);
  const int sx = d.x() > 0 ? 1 : -1, sy = d.y() > 0 ? 1 : -1;
  const double inf = 1e300;
  const double dtx = std::abs(d.x()) > 1e-300 ? cell_ / std::abs(d.x()) : inf;
  const double dty = std::abs(d.y()) > 1e-300 ? cell_ / std::abs(d.y()) : inf;
  double tx = std::abs(d.x()) > 1e-300
                  ? ((gridLo_.x() + (cx + (sx > 0 ? 1 : 0)) * cell_) - a.x()) / d.x()
                  : inf;
  double ty = std::abs(d.y()) > 1e-300
                  ? ((gridLo_.y() + (cy + (sy > 0 ? 1 : 0)) * cell_) - a.y()) / d.y()
                  : inf;
  Box seg;
  seg.add(a);
  seg.add(b);
  for (int guard = 0; guard < gx_ + gy_ + 2; ++guard) {
    const size_t cell = static_cast<size_t>(cy * gx_ + cx);
    for (int i = cellStart_[cell]; i < cellStart_[cell + 1]; ++i) {
      const int k = cellItems_[static_cast<size_t>(i)];
      if (stamp_[static_cast<size_t>(k)] == stampNow_) continue;
      stamp_[static_cast<size_t>(k)] = stampNow_;
      if (k == skip1 || k == skip2 || !seg.overlaps(pieceBox_[static_cast<size_t>(k)])) continue;
      if (pieceBlocks(k, a, b)) return true;
    }
    if (cx == ex && cy == ey) break;
    if (tx < ty) {
      if (tx > t1) break;
      cx += sx;
      tx += dtx;
    } else {
      if (ty > t1) break;
      cy += sy;
      ty += dty;
    }
    if (cx < 0 || cy < 0 || cx >= gx_ || cy >= gy_) break;
  }
  return false;
}

bool Planner::tangent(int v, const Vec2& toward) const {
  const Vec2& o = pos_[static_cast<size_t>(v)];
  const Vec2 d = toward - o;
  const double s1 = cross(d, prev_[static_cast<size_t>(v)] - o);
  const double s2 = cross(d, next_[static_cast<size_t>(v)] - o);
  const double tol = 1e-12 * d.norm();
  return !((s1 < -tol && s2 > tol) || (s1 > tol && s2 < -tol));
}

bool Planner::pointFree(const Vec2& p) const { return obstacleAt(p).empty(); }

std::string Planner::obstacleAt(const Vec2& p) const {
  for (size_t k = 0; k < pieces_.size(); ++k)
    if (strictlyInside(static_cast<int>(k), p)) return names_[static_cast<size_t>(pieceObstacle_[k])];
  return {};
}

bool Planner::segmentFree(const Vec2& a, const Vec2& b) const { return !blocked(a, b, -1, -1); }

std::vector<std::pair<int, int>> Planner::edges() const {
  std::vector<std::pair<int, int>> out;
  for (size_t i = 0; i + 1 < adjStart_.size(); ++i)
    for (int e = adjStart_[i]; e < adjStart_[i + 1]; ++e)
      if (static_cast<int>(i) < adj_[static_cast<size_t>(e)]) out.push_back({static_cast<int>(i), adj_[static_cast<size_t>(e)]});
  return out;
}

static std::string fmtPoint(const Vec2& p) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "(%.3f m, %.3f m)", p.x(), p.y());
  return buf;
}

Result<Path> Planner::plan(const Vec2& start, const Vec2& goal) const {
  if (std::string o = obstacleAt(start); !o.empty())
    return Error{ErrorCode::Refused, "start " + fmtPoint(start) + " is inside obstacle '" + o + "' expanded by the robot radius " +
                 std::to_string(radius_) + " m"};
  if (std::string o = obstacleAt(goal); !o.empty())
    return Error{ErrorCode::Refused, "goal " + fmtPoint(goal) + " is inside obstacle '" + o + "' expanded by the robot radius " +
                 std::to_string(radius_) + " m"};
  if (segmentFree(start, goal)) return Path{{start, goal}, (goal - start).norm()};

  const int n = static_cast<int>(pos_.size());
  const int s = n, t = n + 1;
  auto at = [&](int v) -> const Vec2& { return v == s ? start : (v == t ? goal : pos_[static_cast<size_t>(v)]); };
  std::fill(g_.begin(), g_.end(), 1e300);
  std::fill(closed_.begin(), closed_.end(), 0);
  heap_.clear();
  auto cmp = [](const std::pair<double, int>& x, const std::pair<double, int>& y) { return x.first > y.first; };
  auto relax = [&](int from, int to, double len) {
    const double gn = g_[static_cast<size_t>(from)] + len;
    if (gn >= g_[static_cast<size_t>(to)]) return;
    g_[static_cast<size_t>(to)] = gn;
    parent_[static_cast<size_t>(to)] = from;
    heap_.push_back({gn + (at(to) - goal).norm(), to});
    std::push_heap(heap_.begin(), heap_.end(), cmp);
  };
  g_[static_cast<size_t>(s)] = 0;
  heap_.push_back({(start - goal).norm(), s});
  while (!heap_.empty()) {
    std::pop_heap(heap_.begin(), heap_.end(), cmp);
    const int u = heap_.back().second;
    heap_.pop_back();
    if (closed_[static_cast<size_t>(u)]) continue;
    closed_[static_cast<size_t>(u)] = 1;
    if (u == t) break;
    if (u == s) {
      for (int v = 0; v < n; ++v)
        if (tangent(v, start) && !blocked(start, pos_[static_cast<size_t>(v)], -1, vpiece_[static_cast<size_t>(v)]))
          relax(s, v, (pos_[static_cast<size_t>(v)] - start).norm());
      continue;
    }
    const Vec2& pu = pos_[static_cast<size_t>(u)];
    // Goal edges are tested lazily, only for vertices that A* actually expands.
    if (tangent(u, goal) && !blocked(pu, goal, vpiece_[static_cast<size_t>(u)], -1)) relax(u, t, (goal - pu).norm());
    for (int e = adjStart_[static_cast<size_t>(u)]; e < adjStart_[static_cast<size_t>(u) + 1]; ++e)
      if (!closed_[static_cast<size_t>(adj_[static_cast<size_t>(e)])]) relax(u, adj_[static_cast<size_t>(e)], adjLen_[static_cast<size_t>(e)]);
  }
  if (!closed_[static_cast<size_t>(t)])
    return Error{ErrorCode::Refused, "goal " + fmtPoint(goal) + " is unreachable from " + fmtPoint(start) +
                 " (no collision-free path with robot radius " + std::to_string(radius_) + " m)"};
  Path path;
  path.length = g_[static_cast<size_t>(t)];
  for (int v = t; v != s; v = parent_[static_cast<size_t>(v)]) path.points.push_back(at(v));
  path.points.push_back(start);
  std::reverse(path.points.begin(), path.points.end());
  return path;
}

}  // namespace labseq::platform
