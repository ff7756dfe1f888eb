// The synthetic accuracy set shared by the tests and the benchmark.
#pragma once

#include <cstdint>
#include <numbers>
#include <string>
#include <vector>

#include "devices/vision/center_model.hpp"
#include "devices/vision/lab_data.hpp"
#include "devices/vision/sim_camera.hpp"

namespace labseq::vision {

struct AccuracyOptions {
  int perDeviceAndLight = 5;                        // random displacements per device and illumination
  double maxShift = 0.02;                           // metres, uniform per axis
  double maxRotation = 10.0 * std::numbers::pi / 180;
  double maxTilt = 0.0;                             // radians, uniform per axis
  double maxHeight = 0.0;                           // metres the device is raised or lowered, uniform
  std::vector<std::string> devices;                 // the devices imaged (empty: every device of the lab)
  std::uint64_t seed = 7;
  CenterOptions center;
};

struct AccuracyReport {
  int cases = 0;
  int classified = 0;  // confirmmodel on the first image named the right device unambiguously
  int centred = 0;     // centermodel succeeded
  int images = 0;      // images taken by centermodel over all cases
  std::vector<double> singleShotTranslation;  // metres: |confirmmodel estimate - truth| on the first image
  std::vector<double> singleShotRotation;     // radians
  std::vector<double> translationError;  // metres: true in-plane residual after centermodel (SimCamera::viewOffset)
  std::vector<double> rotationError;     // radians, about the optical axis
  std::vector<std::string> failures;     // one line per failed case
};

// For every device (of the lab or the list), illumination level and random 6-DOF displacement: image
// it, classify it against every model of the engine, then run centermodel, moving the simulated
// camera by each correction, and record the true in-plane residual.
AccuracyReport evaluateAccuracy(const LabData& lab, VisionEngine& engine, const AccuracyOptions& options);

double percentile(std::vector<double> values, double p);  // p in [0, 1]

}  // namespace labseq::vision
