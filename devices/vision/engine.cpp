#include "devices/vision/engine.hpp"

#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>

namespace labseq::vision {

std::string formatLength(double metres) {
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.2f mm", metres * 1e3);
  return buf;
}

std::string formatAngle(double radians) {
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.2f deg", radians * 180.0 / std::numbers::pi);
  return buf;
}

std::string formatPixels(double pixels) {
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.2f px", pixels);
  return buf;
}

VisionEngine::VisionEngine(ColorSet colors, CameraModel camera, EngineParams params)
    : colors_(std::move(colors)), camera_(camera), params_(params), finder_(colors_, params_.regions),
      matcher_(colors_, camera_, params_.match) {}

Result<> VisionEngine::addModel(const Model& model) { return matcher_.addModel(model); }

Result<> VisionEngine::loadModels(const std::string& directory) {
  Result<std::vector<Model>> models = vision::loadModels(directory);
  if (!models) {
    return models.error();
  }
  if (models->empty()) {
    return Error{ErrorCode::Invalid, "no *.model files in " + directory};
  }
  for (const Model& m : *models) {
    if (Result<> s = addModel(m); !s) {
      return s;
    }
  }
  return {};
}

Result<> VisionEngine::analyse(const YuvFrame& frame) {
  ranking_ = nullptr;
  if (Result<> s = finder_.find(frame, regions_); !s) {
    return s;
  }
  ranking_ = &matcher_.classify(regions_);
  return {};
}

Result<Eigen::Isometry3d> VisionEngine::centerRegion(const YuvFrame& frame, std::string_view color) {
  const int c = colors_.find(color);
  if (c < 0) {
    return Error{ErrorCode::Invalid, "centerregion: unknown color '" + std::string(color) + "'"};
  }
  if (Result<> s = finder_.find(frame, regions_); !s) {
    return Error{s.error().code, "centerregion " + std::string(color) + ": " + s.error().message};
  }
  const Region* best = nullptr;
  double bestD = std::numeric_limits<double>::infinity();
  for (const Region& r : regions_) {
    const double d = std::hypot(r.x - camera_.cx, r.y - camera_.cy);
    if (r.color == c && d < bestD) {
      bestD = d;
      best = &r;
    }
  }
  if (best == nullptr) {
    return Error{ErrorCode::NotFound, "centerregion: no region of color '" + std::string(color) + "' in the image"};
  }
  return camera_.toToolFrame(0.0, best->x - camera_.cx, best->y - camera_.cy);
}

Result<Confirmation> VisionEngine::decide(std::string_view device) const {
  const std::vector<DeviceMatch>& rank = *ranking_;
  const MatchParams& mp = params_.match;
  const int want = matcher_.find(device);
  if (want < 0) {
    return Error{ErrorCode::Invalid, "no model for device '" + std::string(device) + "'"};
  }
  const DeviceMatch* mine = nullptr;
  for (const DeviceMatch& m : rank) {
    if (m.model == want) {
      mine = &m;
    }
  }
  const std::string name(device);
  const double limit = matcher_.lseLimit(want);
  if (!mine->found) {
    return Error{ErrorCode::NotFound, name + " not seen: " +
                 (mine->missingColor >= 0 ? "too few regions of color '" + colors_.color(mine->missingColor).name + "'"
                                          : "no assignment of its regions with a plausible rotation (<= " +
                                                formatAngle(mp.maxRotation) + ")") +
                 " (LSE limit " + formatPixels(limit) + ")"};
  }
  if (!mine->accepted) {
    return Error{ErrorCode::NotFound, name + " does not match: LSE " + formatPixels(mine->fit.lse) + " above the limit " + formatPixels(limit)};
  }
  // Accepted candidates rank first by LSE: the best residual wins.
  if (rank.front().model != want) {
    return Error{ErrorCode::NotFound, name + " is not the best match: " + matcher_.model(rank.front().model).device + " fits with LSE " +
                 formatPixels(rank.front().fit.lse) + ", " + name + " with " + formatPixels(mine->fit.lse)};
  }
  Confirmation c;
  c.fit = mine->fit;
  c.lse = mine->fit.lse;
  c.runnerUpLse = std::numeric_limits<double>::infinity();
  if (rank.size() > 1 && rank[1].found) {
    c.runnerUpLse = rank[1].fit.lse;
    c.runnerUp = matcher_.model(rank[1].model).device;
    // a runner-up rejected by its own limit is no rival; an accepted one must fit clearly worse
    if (rank[1].accepted && c.runnerUpLse <= mp.ambiguityRatio * c.lse) {
      return Error{ErrorCode::NotFound, "ambiguous: " + name + " fits with LSE " + formatPixels(c.lse) + " and " + std::string(c.runnerUp) +
                   " with " + formatPixels(c.runnerUpLse) + "; the runner-up must be " + std::to_string(mp.ambiguityRatio) +
                   " times worse"};
    }
  }
  c.displacement = camera_.toToolFrame(c.fit.theta, c.fit.tx, c.fit.ty);
  return c;
}

Result<Confirmation> VisionEngine::confirmModel(const YuvFrame& frame, std::string_view device) {
  if (matcher_.find(device) < 0) {
    return Error{ErrorCode::Invalid, "confirmmodel: no model for device '" + std::string(device) + "'"};
  }
  if (Result<> s = analyse(frame); !s) {
    return Error{s.error().code, "confirmmodel " + std::string(device) + ": " + s.error().message};
  }
  Result<Confirmation> c = decide(device);
  if (!c) {
    return Error{c.error().code, "confirmmodel " + c.error().message};
  }
  return c;
}

Result<SlotSelection> VisionEngine::selectSlot(const YuvFrame& frame, std::string_view device, SlotState state) {
  const int m = matcher_.find(device);
  const char* want = state == SlotState::Free ? "FREE" : "FULL";
  if (m < 0) {
    return Error{ErrorCode::Invalid, "selectslot: no model for device '" + std::string(device) + "'"};
  }
  const Model& model = matcher_.model(m);
  if (model.slots.empty()) {
    return Error{ErrorCode::Invalid, "selectslot: model " + model.device + " has no slots"};
  }
  if (Result<> s = analyse(frame); !s) {
    return Error{s.error().code, "selectslot " + model.device + ": " + s.error().message};
  }
  Result<Confirmation> dev = decide(device);
  if (!dev) {
    return Error{dev.error().code, "selectslot " + dev.error().message};
  }
  const int markColor = colors_.find(state == SlotState::Free ? model.slotColor : model.capColor);
  int other = 0;
  int unseen = 0;
  const int otherColor = colors_.find(state == SlotState::Free ? model.capColor : model.slotColor);
  for (std::size_t i = 0; i < model.slots.size(); ++i) {
    const ModelPoint& s = model.slots[i];
    const Eigen::Vector2d p = matcher_.project(dev->fit, s.x, s.y);
    const double radius = params_.slotRadius * std::sqrt(s.area);
    bool mine = false;
    bool theirs = false;
    for (const Region& r : regions_) {
      if (std::hypot(r.x - p.x(), r.y - p.y()) <= radius) {
        mine = mine || r.color == markColor;
        theirs = theirs || r.color == otherColor;
      }
    }
    if (mine) {
      SlotSelection sel;
      sel.slot = static_cast<int>(i);
      sel.device = *dev;
      sel.pose = camera_.toToolFrame(dev->fit.theta, p.x() - camera_.cx, p.y() - camera_.cy);
      return sel;
    }
    other += theirs ? 1 : 0;
    unseen += theirs ? 0 : 1;
  }
  return Error{ErrorCode::NotFound, "selectslot " + model.device + " " + want + ": no such slot among " + std::to_string(model.slots.size()) +
               " (" + std::to_string(other) + " in the other state, " + std::to_string(unseen) + " not seen)"};
}

}  // namespace labseq::vision
