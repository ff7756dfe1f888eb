#include "platform/planner.hpp"

#include "platform/expand.hpp"
#include "platform/map.hpp"

#include <algorithm>
#include <cmath>

namespace labseq::platform {
namespace {
constexpr double kEps = 1e-9;  // metres: contact within this counts as touching, not entering
}

Planner Planner::build(const Map& map, PlannerOptions options) {
  std::vector<std::string> names;
  for (const Obstacle& o : map.obstacles()) names.push_back(o.name);
  return build(map.polygons(), names, map.robot_radius(), options);
}

Planner Planner::build(const std::vector<Polygon>& obstacles, const std::vector<std::string>& names,
                       double radius, PlannerOptions options) {
  Planner pl;
  pl.radius_ = radius;
  pl.names_ = names;
  for (size_t i = names.size(); i < obstacles.size(); ++i) pl.names_.push_back("obstacle " + std::to_string(i));
  for (size_t i = 0; i < obstacles.size(); ++i)
    for (Polygon& piece : expand_obstacle(obstacles[i], radius, options.max_arc_step)) {
      pl.pieces_.push_back(std::move(piece));
      pl.piece_obstacle_.push_back(static_cast<int>(i));
    }
  for (const Polygon& p : pl.pieces_) {
    pl.piece_box_.push_back(bounding_box(p));
    pl.plane_start_.push_back(static_cast<int>(pl.planes_.size()));
    for (size_t i = 0, n = p.size(); i < n; ++i) {
      const Vec2 d = p[(i + 1) % n] - p[i];
      const double len = d.norm();
      if (len < 1e-15) continue;
      const Vec2 nrm(d.y() / len, -d.x() / len);
      pl.planes_.push_back({nrm.x(), nrm.y(), nrm.dot(p[i])});
    }
  }
  pl.plane_start_.push_back(static_cast<int>(pl.planes_.size()));
  pl.build_grid();

  // Graph vertices: expanded vertices that no other expansion contains.
  for (size_t k = 0; k < pl.pieces_.size(); ++k) {
    const Polygon& p = pl.pieces_[k];
    for (size_t i = 0, n = p.size(); i < n; ++i) {
      bool covered = false;
      for (size_t j = 0; j < pl.pieces_.size() && !covered; ++j)
        covered = j != k && pl.strictly_inside(static_cast<int>(j), p[i]);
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
    pl.adj_start_.push_back(static_cast<int>(pl.adj_.size()));
    for (const auto& [j, len] : list) {
      pl.adj_.push_back(j);
      pl.adj_len_.push_back(len);
    }
  }
  pl.adj_start_.push_back(static_cast<int>(pl.adj_.size()));
  pl.g_.resize(static_cast<size_t>(n + 2));
  pl.parent_.resize(static_cast<size_t>(n + 2));
  pl.closed_.resize(static_cast<size_t>(n + 2));
  pl.heap_.reserve(static_cast<size_t>(n) * 4 + 16);
  return pl;
}

void Planner::build_grid() {
  Box all;
  for (const Box& b : piece_box_) {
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
  grid_lo_ = all.lo;
  gx_ = std::max(1, static_cast<int>(std::ceil(ext.x() / cell_)));
  gy_ = std::max(1, static_cast<int>(std::ceil(ext.y() / cell_)));
  std::vector<std::vector<int>> cells(static_cast<size_t>(gx_ * gy_));
  for (size_t k = 0; k < pieces_.size(); ++k) {
    const Box& b = piece_box_[k];
    const int x0 = std::clamp(static_cast<int>((b.lo.x() - grid_lo_.x()) / cell_), 0, gx_ - 1);
    const int x1 = std::clamp(static_cast<int>((b.hi.x() - grid_lo_.x()) / cell_), 0, gx_ - 1);
    const int y0 = std::clamp(static_cast<int>((b.lo.y() - grid_lo_.y()) / cell_), 0, gy_ - 1);
    const int y1 = std::clamp(static_cast<int>((b.hi.y() - grid_lo_.y()) / cell_), 0, gy_ - 1);
    for (int y = y0; y <= y1; ++y)
      for (int x = x0; x <= x1; ++x) cells[static_cast<size_t>(y * gx_ + x)].push_back(static_cast<int>(k));
  }
  for (const auto& c : cells) {
    cell_start_.push_back(static_cast<int>(cell_items_.size()));
    cell_items_.insert(cell_items_.end(), c.begin(), c.end());
  }
  cell_start_.push_back(static_cast<int>(cell_items_.size()));
  stamp_.assign(pieces_.size(), 0);
}

bool Planner::strictly_inside(int piece, const Vec2& p) const {
  for (int h = plane_start_[static_cast<size_t>(piece)]; h < plane_start_[static_cast<size_t>(piece) + 1]; ++h) {
    const HalfPlane& hp = planes_[static_cast<size_t>(h)];
    if (hp.nx * p.x() + hp.ny * p.y() - hp.c >= -kEps) return false;
  }
  return true;
}

// Cyrus-Beck: does the segment contain a sub-interval strictly inside the convex piece?
bool Planner::piece_blocks(int piece, const Vec2& a, const Vec2& b) const {
  double t0 = 0, t1 = 1;
  for (int h = plane_start_[static_cast<size_t>(piece)]; h < plane_start_[static_cast<size_t>(piece) + 1]; ++h) {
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
  const Vec2 hi = grid_lo_ + cell_ * Vec2(gx_, gy_);
  for (int ax = 0; ax < 2; ++ax) {
    if (std::abs(d[ax]) < 1e-300) {
      if (a[ax] < grid_lo_[ax] || a[ax] > hi[ax]) return false;
      continue;
    }
    double ta = (grid_lo_[ax] - a[ax]) / d[ax], tb = (hi[ax] - a[ax]) / d[ax];
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
  }
  if (t0 > t1) return false;
  ++stamp_now_;
  if (stamp_now_ == 0) {
    std::fill(stamp_.begin(), stamp_.end(), 0);
    stamp_now_ = 1;
  }
  const Vec2 p = a + t0 * d;
  int cx = std::clamp(static_cast<int>((p.x() - grid_lo_.x()) / cell_), 0, gx_ - 1);
  int cy = std::clamp(static_cast<int>((p.y() - grid_lo_.y()) / cell_), 0, gy_ - 1);
  const Vec2 q = a + t1 * d;
  const int ex = std::clamp(static_cast<int>((q.x() - grid_lo_.x()) / cell_), 0, gx_ - 1);
  const int ey = std::clamp(static_cast<int>((q.y() - grid_lo_.y()) / cell_), 0, gy_ - 1);
  const int sx = d.x() > 0 ? 1 : -1, sy = d.y() > 0 ? 1 : -1;
  const double inf = 1e300;
  const double dtx = std::abs(d.x()) > 1e-300 ? cell_ / std::abs(d.x()) : inf;
  const double dty = std::abs(d.y()) > 1e-300 ? cell_ / std::abs(d.y()) : inf;
  double tx = std::abs(d.x()) > 1e-300
                  ? ((grid_lo_.x() + (cx + (sx > 0 ? 1 : 0)) * cell_) - a.x()) / d.x()
                  : inf;
  double ty = std::abs(d.y()) > 1e-300
                  ? ((grid_lo_.y() + (cy + (sy > 0 ? 1 : 0)) * cell_) - a.y()) / d.y()
                  : inf;
  Box seg;
  seg.add(a);
  seg.add(b);
  for (int guard = 0; guard < gx_ + gy_ + 2; ++guard) {
    const size_t cell = static_cast<size_t>(cy * gx_ + cx);
    for (int i = cell_start_[cell]; i < cell_start_[cell + 1]; ++i) {
      const int k = cell_items_[static_cast<size_t>(i)];
      if (stamp_[static_cast<size_t>(k)] == stamp_now_) continue;
      stamp_[static_cast<size_t>(k)] = stamp_now_;
      if (k == skip1 || k == skip2 || !seg.overlaps(piece_box_[static_cast<size_t>(k)])) continue;
      if (piece_blocks(k, a, b)) return true;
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

bool Planner::point_free(const Vec2& p) const { return obstacle_at(p).empty(); }

std::string Planner::obstacle_at(const Vec2& p) const {
  for (size_t k = 0; k < pieces_.size(); ++k)
    if (strictly_inside(static_cast<int>(k), p)) return names_[static_cast<size_t>(piece_obstacle_[k])];
  return {};
}

bool Planner::segment_free(const Vec2& a, const Vec2& b) const { return !blocked(a, b, -1, -1); }

std::vector<std::pair<int, int>> Planner::edges() const {
  std::vector<std::pair<int, int>> out;
  for (size_t i = 0; i + 1 < adj_start_.size(); ++i)
    for (int e = adj_start_[i]; e < adj_start_[i + 1]; ++e)
      if (static_cast<int>(i) < adj_[static_cast<size_t>(e)]) out.push_back({static_cast<int>(i), adj_[static_cast<size_t>(e)]});
  return out;
}

static std::string fmt_point(const Vec2& p) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "(%.3f m, %.3f m)", p.x(), p.y());
  return buf;
}

Result<Path> Planner::plan(const Vec2& start, const Vec2& goal) const {
  if (std::string o = obstacle_at(start); !o.empty())
    return Error{"start " + fmt_point(start) + " is inside obstacle '" + o + "' expanded by the robot radius " +
                 std::to_string(radius_) + " m"};
  if (std::string o = obstacle_at(goal); !o.empty())
    return Error{"goal " + fmt_point(goal) + " is inside obstacle '" + o + "' expanded by the robot radius " +
                 std::to_string(radius_) + " m"};
  if (segment_free(start, goal)) return Path{{start, goal}, (goal - start).norm()};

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
    for (int e = adj_start_[static_cast<size_t>(u)]; e < adj_start_[static_cast<size_t>(u) + 1]; ++e)
      if (!closed_[static_cast<size_t>(adj_[static_cast<size_t>(e)])]) relax(u, adj_[static_cast<size_t>(e)], adj_len_[static_cast<size_t>(e)]);
  }
  if (!closed_[static_cast<size_t>(t)])
    return Error{"goal " + fmt_point(goal) + " is unreachable from " + fmt_point(start) +
                 " (no collision-free path with robot radius " + std::to_string(radius_) + " m)"};
  Path path;
  path.length = g_[static_cast<size_t>(t)];
  for (int v = t; v != s; v = parent_[static_cast<size_t>(v)]) path.points.push_back(at(v));
  path.points.push_back(start);
  std::reverse(path.points.begin(), path.points.end());
  return path;
}

}  // namespace labseq::platform
