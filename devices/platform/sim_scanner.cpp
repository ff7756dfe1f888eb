#include "devices/platform/sim_scanner.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace labseq::platform {

SimScanner::SimScanner(const ScanScene& scene, const ScannerMount& mount, const SimScannerConfig& config, uint32_t seed)
    : scene_(scene), mount_(mount), cfg_(config), noise_(0x9E3779B97F4A7C15ULL * (seed + 1ULL)) {
  if (cfg_.beams < 1 || cfg_.beams > LaserScan::kMaxBeams)
    throw std::invalid_argument("simulated scanner: " + std::to_string(cfg_.beams) + " beams (allowed 1.." +
                                std::to_string(LaserScan::kMaxBeams) + ")");
  if (!(cfg_.angleIncrement > 0) || !(cfg_.rangeMax > 0))
    throw std::invalid_argument("simulated scanner: angle increment and range must be positive");
  for (int i = 0; i < cfg_.beams; ++i) {
    const double a = cfg_.angleMin + i * cfg_.angleIncrement;
    cos_[static_cast<size_t>(i)] = std::cos(a);
    sin_[static_cast<size_t>(i)] = std::sin(a);
  }
  scan_.angleMin = static_cast<float>(cfg_.angleMin);
  scan_.angleIncrement = static_cast<float>(cfg_.angleIncrement);
  scan_.rangeMax = static_cast<float>(cfg_.rangeMax);
  scan_.count = cfg_.beams;
  scan_.sequence = 0;
}

namespace {

// wrapAngle (std::remainder by 2 pi) for |a| < 3 pi, to the bit: a - 2 pi and a + 2 pi are exact
// there (Sterbenz), and remainder's tie at +-pi keeps a, as this does.
inline double wrapNear(double a) {
  if (std::abs(a) >= 3 * M_PI) return wrapAngle(a);
  if (a > M_PI) return a - 2 * M_PI;
  if (a < -M_PI) return a + 2 * M_PI;
  return a;
}

}  // namespace

// Calls hit(i) for every beam whose direction lies within [lo, lo + span] (rad, scanner frame,
// span < pi), plus one beam of margin each side (the callers' own tests reject a miss). The
// reference (kAllBeams) calls it for every beam.
template <bool kAllBeams, class Hit>
void SimScanner::forBeams(double lo, double span, Hit&& hit) {
  if constexpr (kAllBeams) {
    (void)lo;
    (void)span;
    for (int i = 0; i < cfg_.beams; ++i) hit(i);
  } else {
    const double inc = cfg_.angleIncrement;
    double rel = std::fmod(lo - cfg_.angleMin, 2 * M_PI);
    if (rel < 0) rel += 2 * M_PI;
    for (const double shift : {0.0, -2 * M_PI}) {  // the interval may wrap past the field of view's start
      const int i0 = std::max(0, static_cast<int>(std::ceil((rel + shift) / inc)) - 1);
      const int i1 = std::min(cfg_.beams - 1, static_cast<int>(std::floor((rel + shift + span) / inc)) + 1);
      for (int i = i0; i <= i1; ++i) hit(i);
    }
  }
}

// The noise-free scan from the platform pose p: echo_, cleanRange_, cleanIntensity_.
template <bool kAllBeams>
void SimScanner::cast(const Pose2& p) {
  const double c = std::cos(p.phi), s = std::sin(p.phi);
  const Vec2 origin(p.x + c * mount_.x - s * mount_.y, p.y + s * mount_.x + c * mount_.y);
  const double ch = std::cos(p.phi + mount_.theta), sh = std::sin(p.phi + mount_.theta);
  auto local = [&](const Vec2& w) {
    const Vec2 d = w - origin;
    return Vec2(ch * d.x() + sh * d.y(), -sh * d.x() + ch * d.y());
  };
  const double none = cfg_.rangeMax + 1;
  std::fill_n(hit_.begin(), cfg_.beams, none);
  std::fill_n(surface_.begin(), cfg_.beams, Surface::None);

  for (const ScanScene::Segment& seg : scene_.segments()) {
    const Vec2 a = local(seg.a), b = local(seg.b), e = b - a;
    const double ae = cross(a, e);
    // Polygons are counter-clockwise: an edge whose outside faces away (ae >= 0) is never the
    // first thing a beam meets; nor is one edge-on or out of reach.
    if (ae > -1e-12 || pointSegmentDistance(Vec2::Zero(), a, b) > cfg_.rangeMax) continue;
    const double ta = std::atan2(a.y(), a.x()), span = wrapNear(std::atan2(b.y(), b.x()) - ta);
    forBeams<kAllBeams>(span >= 0 ? ta : ta + span, std::abs(span), [&](int i) {
      const size_t k = static_cast<size_t>(i);
      const Vec2 d(cos_[k], sin_[k]);
      const double den = cross(d, e);
      if (den == 0) return;
      const double t = ae / den, u = cross(a, d) / den;
      if (t > 0 && u >= 0 && u <= 1 && t < hit_[k]) {
        hit_[k] = t;
        surface_[k] = Surface::Wall;
      }
    });
  }
  for (const ScanScene::Circle& circle : scene_.circles()) {
    if (!circle.used || circle.surface != Surface::Obstacle) continue;
    const Vec2 q = local(circle.c);
    const double dist = q.norm(), r = circle.r;
    if (dist <= r || dist - r > cfg_.rangeMax) continue;  // scanner inside, or out of reach
    const double half = std::asin(r / dist);
    forBeams<kAllBeams>(std::atan2(q.y(), q.x()) - half, 2 * half, [&](int i) {
      const size_t k = static_cast<size_t>(i);
      const double along = cos_[k] * q.x() + sin_[k] * q.y();
      const double disc = r * r - (dist * dist - along * along);
      if (disc < 0) return;
      const double t = along - std::sqrt(disc);
      if (t > 0 && t < hit_[k]) {
        hit_[k] = t;
        surface_[k] = Surface::Obstacle;
      }
    });
  }
  // Reflectors are smaller than a beam's footprint far away: a beam (as wide as the angular
  // increment) that covers a fraction f of one reads a mix of its RSSI and the background's.
  std::fill_n(cover_.begin(), cfg_.beams, 0.0);
  const double inc = cfg_.angleIncrement;
  for (const ScanScene::Circle& circle : scene_.circles()) {
    if (!circle.used || circle.surface != Surface::Reflector) continue;
    const Vec2 q = local(circle.c);
    const double dist = q.norm(), r = circle.r;
    if (dist <= r || dist - r > cfg_.rangeMax) continue;
    const double half = std::asin(r / dist), centre = std::atan2(q.y(), q.x());
    forBeams<kAllBeams>(centre - half - inc / 2, 2 * half + inc, [&](int i) {
      const size_t k = static_cast<size_t>(i);
      const double beam = cfg_.angleMin + i * inc;
      const double off = wrapNear(beam - centre);
      const double overlap = std::min(off + inc / 2, half) - std::max(off - inc / 2, -half);
      if (overlap <= 0) return;
      const double along = cos_[k] * q.x() + sin_[k] * q.y();
      const double t = along - std::sqrt(std::max(0.0, r * r - (dist * dist - along * along)));
      if (t <= 0 || t >= hit_[k]) return;  // behind a wall or an obstacle
      cover_[k] = std::min(1.0, overlap / inc);
      reflectorRange_[k] = t;
    });
  }

  for (size_t k = 0; k < static_cast<size_t>(cfg_.beams); ++k) {
    const bool background = hit_[k] <= cfg_.rangeMax;
    echo_[k] = background || cover_[k] != 0;
    if (!echo_[k]) continue;
    const double f = cover_[k];
    const double behind = !background ? 0.0 : surface_[k] == Surface::Obstacle ? cfg_.obstacleIntensity : cfg_.wallIntensity;
    cleanIntensity_[k] = static_cast<float>(f * cfg_.reflectorIntensity + (1 - f) * behind);
    // The echo is the reflector's where its share of the returned light dominates.
    cleanRange_[k] = f * cfg_.reflectorIntensity >= (1 - f) * behind ? reflectorRange_[k] : hit_[k];
  }
}

void SimScanner::capture(const Pose2& p, double stamp) {
  if (health_ != ScannerHealth::Ok) return;
  const bool same = castValid_ && cfg_.reuseCast && p.x == castPose_.x && p.y == castPose_.y && p.phi == castPose_.phi &&
                    scene_.revision() == castRevision_;
  if (!same) {
    if (cfg_.cast == SimScannerConfig::Cast::BruteForce)
      cast<true>(p);
    else
      cast<false>(p);
    castValid_ = true;
    castPose_ = p;
    castRevision_ = scene_.revision();
    ++casts_;
  }
  // Every scan is new noise, also on a kept cast.
  scan_.stamp = stamp;
  ++scan_.sequence;
  for (size_t k = 0; k < static_cast<size_t>(cfg_.beams); ++k) {
    if (!echo_[k]) {
      scan_.ranges[k] = scan_.intensities[k] = 0;
      continue;
    }
    const double n1 = noise_(), n2 = noise_();
    scan_.ranges[k] = static_cast<float>(std::max(0.001, cleanRange_[k] + cfg_.rangeSigma * n1));
    scan_.intensities[k] = std::clamp(cleanIntensity_[k] + cfg_.intensitySigma * static_cast<float>(n2), 0.0f, 255.0f);
  }
  fresh_ = true;
}

bool SimScanner::takeScan(LaserScan& out) {
  if (!fresh_ || health_ != ScannerHealth::Ok) return false;
  fresh_ = false;
  out = scan_;
  return true;
}

}  // namespace labseq::platform
