#include "devices/vision/sim_camera.hpp"

#include <algorithm>
#include <cmath>

namespace labseq::vision {

const char* toString(Illumination light) {
  switch (light) {
    case Illumination::Overexposed: return "overexposed";
    case Illumination::Normal: return "normal";
    case Illumination::Dark: return "dark";
    case Illumination::VeryDark: return "very dark";
  }
  return "?";
}

IlluminationModel illuminationModel(Illumination light) {
  switch (light) {
    case Illumination::Overexposed: return {1.7, 40.0, 0.8, 2.0, 2.0};
    case Illumination::Normal: return {1.0, 0.0, 1.0, 2.0, 1.5};
    case Illumination::Dark: return {0.45, 4.0, 0.5, 2.0, 2.5};
    case Illumination::VeryDark: return {0.18, 3.0, 0.3, 2.5, 3.5};
  }
  return {1.0, 0.0, 1.0, 2.0, 1.5};
}

Eigen::Isometry3d planarIsometry(double x, double y, double theta) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = Eigen::AngleAxisd(theta, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  t.translation() = Eigen::Vector3d(x, y, 0.0);
  return t;
}

Eigen::Isometry3d residualPose(const Displacement& d, double viewingHeight) {
  Eigen::Isometry3d tilt = Eigen::Isometry3d::Identity();
  tilt.linear() = (Eigen::AngleAxisd(d.tiltY, Eigen::Vector3d::UnitY()) *
                   Eigen::AngleAxisd(d.tiltX, Eigen::Vector3d::UnitX())).toRotationMatrix();
  const Eigen::Translation3d nominal(0.0, 0.0, viewingHeight);
  // device in the camera frame: moved in the plane, raised, then tilted about its own origin
  const Eigen::Isometry3d device = planarIsometry(d.x, d.y, d.theta) * Eigen::Translation3d(0.0, 0.0, -d.z) * nominal * tilt;
  return device * nominal.inverse();
}

SimCamera::SimCamera(const LabData& lab, const DeviceLayout& device, CameraModel camera, std::uint64_t seed)
    : device_(device), lab_(lab), camera_(camera), rng_(seed), full_(device.slots.size(), false) {
  nominal_ = Eigen::Isometry3d::Identity();
  nominal_.translation() = Eigen::Vector3d(0.0, 0.0, camera_.viewingHeight);
  setDisplacement({});
  buildShapes();
}

void SimCamera::setDisplacement(const Displacement& d) { setResidual(residualPose(d, camera_.viewingHeight)); }

void SimCamera::setResidual(const Eigen::Isometry3d& residual) {
  devicePose_ = residual * nominal_;
  cameraPose_ = Eigen::Isometry3d::Identity();
}

void SimCamera::setSlotFull(std::size_t slot, bool full) {
  if (slot < full_.size()) {
    full_[slot] = full;
    buildShapes();
  }
}

void SimCamera::moveCamera(const Eigen::Isometry3d& correction) { cameraPose_ = cameraPose_ * correction; }

Eigen::Isometry3d SimCamera::residual() const { return cameraPose_.inverse() * devicePose_ * nominal_.inverse(); }

ViewOffset SimCamera::viewOffset() const {
  const Eigen::Isometry3d seen = cameraPose_.inverse() * devicePose_;
  const Eigen::Matrix3d& r = seen.linear();
  ViewOffset v;
  v.x = seen.translation().x();
  v.y = seen.translation().y();
  v.height = camera_.viewingHeight - seen.translation().z();
  v.theta = std::atan2(r(1, 0), r(0, 0));
  v.tilt = std::acos(std::clamp(r(2, 2), -1.0, 1.0));
  return v;
}

void SimCamera::buildShapes() {
  shapes_.clear();
  const auto add = [&](const LabelShape& l) {
    const double a = lab_.colorAngle(l.color).value_or(0.0);
    shapes_.push_back(Shape{l.kind, l.x, l.y, -l.z, l.radius, l.width / 2, l.length / 2, std::cos(l.angle),
                            std::sin(l.angle), static_cast<float>(l.luma),
                            static_cast<float>(l.saturation * std::cos(a)),
                            static_cast<float>(l.saturation * std::sin(a))});
  };
  for (const auto& l : device_.labels) {
    add(l);
  }
  for (std::size_t i = 0; i < device_.slots.size(); ++i) {
    const SlotDef& s = device_.slots[i];
    LabelShape l;
    l.x = s.x;
    l.y = s.y;
    if (full_[i]) {  // a tube cap, standing above the rack and a little wider than the marker
      l.color = device_.capColor;
      l.radius = s.radius * 1.2;
      l.z = 0.004;
      l.luma = 90.0;
    } else {
      l.color = device_.slotColor;
      l.radius = s.radius;
    }
    add(l);
  }
  std::stable_sort(shapes_.begin(), shapes_.end(), [](const Shape& a, const Shape& b) { return a.z < b.z; });
}

Result<> SimCamera::grab(YuvFrame& out) {
  const int w = camera_.width;
  const int h = camera_.height;
  out.create(w, h);
  cv::Mat yf(h, w, CV_32F);
  cv::Mat uf(h / 2, w / 2, CV_32F, cv::Scalar(0));
  cv::Mat vf(h / 2, w / 2, CV_32F, cv::Scalar(0));
  // Camera frame -> device frame (z into the device); each pixel's ray is intersected with the plane
  // of every label, nearest first, so any 6-DOF pose renders with its scale and perspective.
  const Eigen::Isometry3d toDevice = (cameraPose_.inverse() * devicePose_).inverse();
  const Eigen::Vector3d o = toDevice.translation();
  const Eigen::Matrix3d rot = toDevice.linear();
  for (int py = 0; py < h; ++py) {
    float* yrow = yf.ptr<float>(py);
    float* urow = uf.ptr<float>(py / 2);
    float* vrow = vf.ptr<float>(py / 2);
    for (int px = 0; px < w; ++px) {
      const Eigen::Vector3d d = rot * Eigen::Vector3d((px - camera_.cx) / camera_.focal,
                                                      (py - camera_.cy) / camera_.focal, 1.0);
      float Y = 0.0F;
      float U = 0.0F;
      float V = 0.0F;
      bool hit = false;
      for (const Shape& s : shapes_) {
        const double lambda = (s.z - o.z()) / d.z();
        if (!(lambda > 0.0)) {
          continue;  // the plane is behind the camera (or parallel to the ray)
        }
        const double qx = o.x() + lambda * d.x() - s.x;
        const double qy = o.y() + lambda * d.y() - s.y;
        bool in = false;
        if (s.kind == LabelShape::Kind::Disc) {
          in = qx * qx + qy * qy <= s.r * s.r;
        } else {
          const double a = s.cosA * qx + s.sinA * qy;
          const double b = -s.sinA * qx + s.cosA * qy;
          in = std::abs(a) <= s.halfW && std::abs(b) <= s.halfL;
        }
        if (in) {
          Y = s.yv;
          U = s.u;
          V = s.v;
          hit = true;
          break;
        }
      }
      if (!hit) {  // grey device surface with a texture that moves with the device, faint color cast
        const double lambda = -o.z() / d.z();
        const double bx = o.x() + lambda * d.x();
        const double by = o.y() + lambda * d.y();
        // In float: the texture needs no more, and float sin is several times cheaper than double
        // (this line was a quarter of the dry run's CPU).
        Y = 140.0F + 25.0F * std::sin(static_cast<float>(bx * 310.0)) * std::sin(static_cast<float>(by * 230.0));
        U = 3.0F;
        V = -2.0F;
      }
      yrow[px] = Y;
      urow[px / 2] += 0.25F * U;
      vrow[px / 2] += 0.25F * V;
    }
  }
  const IlluminationModel m = illuminationModel(light_);
  cv::Mat ny(h, w, CV_32F);
  cv::Mat nu(h / 2, w / 2, CV_32F);
  cv::Mat nv(h / 2, w / 2, CV_32F);
  rng_.fill(ny, cv::RNG::NORMAL, 0.0, m.noiseY);
  rng_.fill(nu, cv::RNG::NORMAL, 0.0, m.noiseC);
  rng_.fill(nv, cv::RNG::NORMAL, 0.0, m.noiseC);
  for (int py = 0; py < h; ++py) {
    const float* yrow = yf.ptr<float>(py);
    const float* nrow = ny.ptr<float>(py);
    std::uint8_t* o8 = out.y.ptr<std::uint8_t>(py);
    for (int px = 0; px < w; ++px) {
      o8[px] = cv::saturate_cast<std::uint8_t>(m.gain * yrow[px] + m.offset + nrow[px]);
    }
  }
  for (int cy = 0; cy < h / 2; ++cy) {
    for (int cx = 0; cx < w / 2; ++cx) {
      // Overexposure washes colors out where the luma clips.
      const double luma = 0.25 * (yf.at<float>(2 * cy, 2 * cx) + yf.at<float>(2 * cy, 2 * cx + 1) +
                                  yf.at<float>(2 * cy + 1, 2 * cx) + yf.at<float>(2 * cy + 1, 2 * cx + 1));
      const double over = std::max(0.0, m.gain * luma + m.offset - 255.0);
      const double k = m.chroma * std::max(0.25, 1.0 - over / 150.0);
      out.u.at<std::uint8_t>(cy, cx) = cv::saturate_cast<std::uint8_t>(128.0 + k * uf.at<float>(cy, cx) + nu.at<float>(cy, cx));
      out.v.at<std::uint8_t>(cy, cx) = cv::saturate_cast<std::uint8_t>(128.0 + k * vf.at<float>(cy, cx) + nv.at<float>(cy, cx));
    }
  }
  return {};
}

}  // namespace labseq::vision
