#include "devices/vision/evaluation.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>

namespace labseq::vision {

double percentile(std::vector<double> values, double p) {
  if (values.empty()) {
    return 0.0;
  }
  std::sort(values.begin(), values.end());
  const auto i = static_cast<std::size_t>(std::ceil(p * static_cast<double>(values.size()))) ;
  return values[std::min(values.size() - 1, i == 0 ? 0 : i - 1)];
}

AccuracyReport evaluateAccuracy(const LabData& lab, VisionEngine& engine, const AccuracyOptions& o) {
  AccuracyReport rep;
  std::mt19937_64 rng(o.seed);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  const Illumination lights[] = {Illumination::Overexposed, Illumination::Normal, Illumination::Dark,
                                 Illumination::VeryDark};
  std::uint64_t caseSeed = o.seed * 1000;
  for (const DeviceLayout& dev : lab.devices) {
    if (!o.devices.empty() && std::find(o.devices.begin(), o.devices.end(), dev.name) == o.devices.end()) {
      continue;
    }
    for (Illumination light : lights) {
      for (int k = 0; k < o.perDeviceAndLight; ++k) {
        const Displacement d{o.maxShift * unit(rng), o.maxShift * unit(rng), o.maxRotation * unit(rng),
                             o.maxTilt * unit(rng), o.maxTilt * unit(rng), o.maxHeight * unit(rng)};
        SimCamera cam(lab, dev, engine.camera(), ++caseSeed);
        cam.setIllumination(light);
        cam.setDisplacement(d);
        ++rep.cases;
        char what[160];
        std::snprintf(what, sizeof what, "%s %s x=%.1fmm y=%.1fmm rot=%.1fdeg: ", dev.name.c_str(), toString(light),
                      d.x * 1e3, d.y * 1e3, d.theta * 180 / std::numbers::pi);
        YuvFrame frame;
        (void)cam.grab(frame);
        Result<Confirmation> c = engine.confirmModel(frame, dev.name);
        if (!c) {
          rep.failures.push_back(what + c.error().message);
        } else {
          ++rep.classified;
          const ViewOffset v = cam.viewOffset();
          const Eigen::Isometry3d err = c->displacement.inverse() * planarIsometry(v.x, v.y, v.theta);
          rep.singleShotTranslation.push_back(err.translation().head<2>().norm());
          rep.singleShotRotation.push_back(Eigen::AngleAxisd(err.linear()).angle());
        }
        CenterModelAction action;
        const Result<> started = action.start(engine, dev.name, [&cam](YuvFrame& f) { return cam.grab(f); }, o.center);
        ActionStatus st = started ? action.step(0.0) : ActionStatus::Failed;
        while (st == ActionStatus::Running) {
          cam.moveCamera(action.correction());  // the arm move
          st = action.step(0.0);
        }
        rep.images += action.tries();
        if (st != ActionStatus::Succeeded) {
          rep.failures.push_back(what + (started ? action.message() : started.error().message));
          continue;
        }
        ++rep.centred;
        const ViewOffset res = cam.viewOffset();
        rep.translationError.push_back(std::hypot(res.x, res.y));
        rep.rotationError.push_back(std::abs(res.theta));
      }
    }
  }
  return rep;
}

}  // namespace labseq::vision
