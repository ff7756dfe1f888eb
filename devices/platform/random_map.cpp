#include "devices/platform/random_map.hpp"

#include <algorithm>

namespace labseq::platform {

std::vector<Polygon> randomConvexPolygons(std::mt19937& rng, int n, double size, double rmin, double rmax) {
  std::uniform_real_distribution<double> pos(0, size), rad(rmin, rmax), ang(0, 2 * M_PI);
  std::uniform_int_distribution<int> nv(4, 7);
  std::vector<Polygon> out;
  for (int i = 0; i < n; ++i) {
    const Vec2 c(pos(rng), pos(rng));
    const double r = rad(rng);
    std::vector<double> a(static_cast<size_t>(nv(rng)));
    for (double& x : a) x = ang(rng);
    std::sort(a.begin(), a.end());
    Polygon p;
    for (double x : a) p.push_back(c + r * Vec2(std::cos(x), std::sin(x)));
    if (std::abs(signedArea(p)) < 0.05 * r * r) {  // nearly degenerate sliver: use a square
      p = {c + Vec2(-r, -r) * 0.7, c + Vec2(r, -r) * 0.7, c + Vec2(r, r) * 0.7, c + Vec2(-r, r) * 0.7};
    }
    out.push_back(p);
  }
  return out;
}

}  // namespace labseq::platform
