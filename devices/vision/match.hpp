// Model matching: assign image regions to model points by color, fit xy translation + z rotation.
#pragma once

#include <array>
#include <limits>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "devices/vision/camera_model.hpp"
#include "devices/vision/color_set.hpp"
#include "devices/vision/model.hpp"
#include "devices/vision/regions.hpp"

namespace labseq::vision {

inline constexpr int kMaxModelPoints = 16;

struct MatchParams {
  double lseLimit = 3.0;        // RMS residual in luma pixels above which a device does not match (a model may set its own)
  double ambiguityRatio = 2.0;  // an accepted runner-up must fit this many times worse than the winner
  long maxAssignments = 200000; // bound on the enumeration of same-color assignments per model
  double maxRotation = 0.5236;  // radians (30 deg); an assignment implying more is implausible
};

// p_image = R(theta) * p_model + t, both relative to the principal point, in luma pixels.
struct PlanarFit {
  double theta = 0.0;
  double tx = 0.0;
  double ty = 0.0;
  double lse = std::numeric_limits<double>::infinity();  // RMS residual, luma pixels
};

struct DeviceMatch {
  int model = -1;
  bool found = false;     // a consistent assignment exists (lse may still be above the limit)
  bool accepted = false;  // found and lse within the model's limit: a candidate of the classification
  PlanarFit fit;
  std::array<int, kMaxModelPoints> assignment{};  // region index per model point
  int missingColor = -1;  // when !found: a model color with too few regions in the image
};

class Matcher {
 public:
  Matcher(const ColorSet& colors, const CameraModel& camera, MatchParams params = {});

  // Resolves colors and precomputes the pseudo-inverse (M^T M)^-1 M^T of the model's point matrix.
  Result<> addModel(const Model& model);
  int find(std::string_view device) const;
  int size() const { return static_cast<int>(models_.size()); }
  const Model& model(int i) const { return models_[static_cast<std::size_t>(i)].model; }
  const MatchParams& params() const { return params_; }

  // Best assignment of one model; allocation-free after warm-up.
  DeviceMatch match(int model, const std::vector<Region>& regions);
  // All models: the accepted candidates by LSE (best first: the device seen), then those rejected
  // for an LSE above their limit, then those without a consistent assignment.
  const std::vector<DeviceMatch>& classify(const std::vector<Region>& regions);
  double lseLimit(int model) const;  // the model's own limit, else MatchParams::lseLimit
  // Transforms a model point (training-image pixels) into the current image with a fit.
  Eigen::Vector2d project(const PlanarFit& fit, double x, double y) const;

 private:
  using Pinv = Eigen::Matrix<double, 4, Eigen::Dynamic, 0, 4, 2 * kMaxModelPoints>;
  struct Bound {
    Model model;
    std::vector<int> color;          // color index per point
    std::vector<Eigen::Vector2d> p;  // points relative to the principal point
    Eigen::Vector2d mean;
    Pinv pinv;
  };
  void enumerate(const Bound& b, int k, const std::vector<Region>& regions, DeviceMatch& best);
  PlanarFit fit(const Bound& b, const std::vector<Region>& regions) const;

  const ColorSet& colors_;
  CameraModel camera_;
  MatchParams params_;
  std::vector<Bound> models_;
  std::vector<DeviceMatch> ranking_;
  std::vector<char> used_;
  std::array<int, kMaxModelPoints> current_{};
  long visited_ = 0;
};

}  // namespace labseq::vision
