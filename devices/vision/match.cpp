#include "devices/vision/match.hpp"

#include <algorithm>
#include <cmath>

#include <Eigen/Dense>

namespace labseq::vision {

Matcher::Matcher(const ColorSet& colors, const CameraModel& camera, MatchParams params)
    : colors_(colors), camera_(camera), params_(params) {}

Result<> Matcher::addModel(const Model& model) {
  const int n = static_cast<int>(model.points.size());
  if (n < 2) {
    return Error{ErrorCode::Invalid, "model " + model.device + " has " + std::to_string(n) + " point(s); matching needs at least 2"};
  }
  if (n > kMaxModelPoints) {
    return Error{ErrorCode::Invalid, "model " + model.device + " has " + std::to_string(n) + " points; at most " +
                 std::to_string(kMaxModelPoints) + " are supported"};
  }
  if (find(model.device) >= 0) {
    return Error{ErrorCode::Invalid, "model " + model.device + " added twice"};
  }
  Bound b;
  b.model = model;
  b.mean.setZero();
  // Rows [xm -ym 1 0; ym xm 0 1] * (c, s, tx, ty) = (xi, yi); sin and cos taken as independent.
  Eigen::MatrixXd m(2 * n, 4);
  for (int i = 0; i < n; ++i) {
    const ModelPoint& mp = model.points[static_cast<std::size_t>(i)];
    const int c = colors_.find(mp.color);
    if (c < 0) {
      return Error{ErrorCode::Invalid, "model " + model.device + " uses color '" + mp.color + "' which is not in the color set"};
    }
    const Eigen::Vector2d p(mp.x - camera_.cx, mp.y - camera_.cy);
    b.color.push_back(c);
    b.p.push_back(p);
    b.mean += p / n;
    m.row(2 * i) << p.x(), -p.y(), 1.0, 0.0;
    m.row(2 * i + 1) << p.y(), p.x(), 0.0, 1.0;
  }
  const Eigen::Matrix4d normal = m.transpose() * m;
  Eigen::FullPivLU<Eigen::Matrix4d> lu(normal);
  if (!lu.isInvertible()) {
    return Error{ErrorCode::Invalid, "model " + model.device + ": its points coincide, the displacement is not determined"};
  }
  b.pinv = lu.inverse() * m.transpose();
  models_.push_back(std::move(b));
  ranking_.resize(models_.size());
  return {};
}

int Matcher::find(std::string_view device) const {
  for (std::size_t i = 0; i < models_.size(); ++i) {
    if (models_[i].model.device == device) {
      return static_cast<int>(i);
    }
  }
  return -1;
}

PlanarFit Matcher::fit(const Bound& b, const std::vector<Region>& regions) const {
  const int n = static_cast<int>(b.p.size());
  Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 2 * kMaxModelPoints, 1> img(2 * n);
  Eigen::Vector2d meanImg = Eigen::Vector2d::Zero();
  for (int i = 0; i < n; ++i) {
    const Region& r = regions[static_cast<std::size_t>(current_[static_cast<std::size_t>(i)])];
    img(2 * i) = r.x - camera_.cx;
    img(2 * i + 1) = r.y - camera_.cy;
    meanImg += Eigen::Vector2d(img(2 * i), img(2 * i + 1)) / n;
  }
  const Eigen::Vector4d u = b.pinv * img;
  // Re-normalize: keep the rotation angle, then the best translation for that pure rotation.
  PlanarFit f;
  f.theta = std::atan2(u(1), u(0));
  const Eigen::Rotation2Dd rot(f.theta);
  const Eigen::Vector2d t = meanImg - rot * b.mean;
  f.tx = t.x();
  f.ty = t.y();
  double sq = 0.0;
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector2d e = rot * b.p[static_cast<std::size_t>(i)] + t - Eigen::Vector2d(img(2 * i), img(2 * i + 1));
    sq += e.squaredNorm();
  }
  f.lse = std::sqrt(sq / n);
  return f;
}

void Matcher::enumerate(const Bound& b, int k, const std::vector<Region>& regions, DeviceMatch& best) {
  if (visited_ >= params_.maxAssignments) {
    return;
  }
  if (k == static_cast<int>(b.p.size())) {
    ++visited_;
    const PlanarFit f = fit(b, regions);
    if (std::abs(f.theta) <= params_.maxRotation && f.lse < best.fit.lse) {
      best.fit = f;
      best.found = true;
      best.assignment = current_;
    }
    return;
  }
  const int color = b.color[static_cast<std::size_t>(k)];
  for (std::size_t r = 0; r < regions.size(); ++r) {
    if (regions[r].color != color || used_[r] != 0) {
      continue;
    }
    used_[r] = 1;
    current_[static_cast<std::size_t>(k)] = static_cast<int>(r);
    enumerate(b, k + 1, regions, best);
    used_[r] = 0;
  }
}

DeviceMatch Matcher::match(int model, const std::vector<Region>& regions) {
  const Bound& b = models_[static_cast<std::size_t>(model)];
  DeviceMatch best;
  best.model = model;
  // A color with fewer image regions than model points: no assignment, say which color.
  for (std::size_t i = 0; i < b.color.size(); ++i) {
    const int c = b.color[i];
    const auto need = std::count(b.color.begin(), b.color.end(), c);
    const auto have = std::count_if(regions.begin(), regions.end(), [c](const Region& r) { return r.color == c; });
    if (have < need) {
      best.missingColor = c;
      return best;
    }
  }
  if (used_.size() < regions.size()) {
    used_.resize(regions.size(), 0);  // grows only on warm-up
  }
  visited_ = 0;
  enumerate(b, 0, regions, best);
  best.accepted = best.found && best.fit.lse <= lseLimit(model);
  return best;
}

const std::vector<DeviceMatch>& Matcher::classify(const std::vector<Region>& regions) {
  for (std::size_t i = 0; i < models_.size(); ++i) {
    ranking_[i] = match(static_cast<int>(i), regions);
  }
  // The paper's rule: the least-squares error decides; a residual above the model's limit rejects it.
  std::sort(ranking_.begin(), ranking_.end(), [](const DeviceMatch& a, const DeviceMatch& b) {
    return a.accepted != b.accepted ? a.accepted : a.fit.lse < b.fit.lse;
  });
  return ranking_;
}

double Matcher::lseLimit(int model) const {
  const double own = models_[static_cast<std::size_t>(model)].model.lseLimit;
  return own > 0.0 ? own : params_.lseLimit;
}

Eigen::Vector2d Matcher::project(const PlanarFit& f, double x, double y) const {
  const Eigen::Vector2d p = Eigen::Rotation2Dd(f.theta) * Eigen::Vector2d(x - camera_.cx, y - camera_.cy) +
                            Eigen::Vector2d(f.tx, f.ty);
  return {p.x() + camera_.cx, p.y() + camera_.cy};
}

}  // namespace labseq::vision
