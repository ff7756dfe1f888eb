#include "devices/vision/debug_pictures.hpp"
#include "devices/vision/png_file.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>

#include <opencv2/imgproc.hpp>

namespace labseq::vision {

namespace {

// A saturated BGR swatch of a U/V angle, for drawing regions in "their" color.
cv::Scalar hueColor(double angle) {
  const double y = 128.0;
  const double u = 100.0 * std::cos(angle);
  const double v = 100.0 * std::sin(angle);
  const auto clip = [](double x) { return std::min(255.0, std::max(0.0, x)); };
  return {clip(y + 2.032 * u), clip(y - 0.395 * u - 0.581 * v), clip(y + 1.140 * v)};
}

Result<> write(const std::string& path, const cv::Mat& img, std::vector<std::string>& written) {
  if (Result<> s = writePng(path, img); !s) {
    return Error{s.error().code, "debug picture: " + s.error().message};
  }
  written.push_back(path);
  return {};
}

}  // namespace

Result<std::vector<std::string>> writeDebugPictures(VisionEngine& engine, const YuvFrame& frame,
                                                    const std::string& directory, const std::string& prefix) {
  if (Result<> s = validate(frame); !s) {
    return Error{s.error().code, "vision debug: " + s.error().message};
  }
  std::error_code ec;
  std::filesystem::create_directories(directory, ec);
  if (ec) {
    return Error{ErrorCode::Io, "vision debug: cannot create " + directory + ": " + ec.message()};
  }
  const ColorSet& colors = engine.colors();
  const std::string base = directory + "/" + prefix;
  std::vector<std::string> written;
  const cv::Size full(frame.width(), frame.height());
  cv::Mat combined = cv::Mat::zeros(frame.u.size(), CV_8UC1);
  for (int c = 0; c < colors.size(); ++c) {
    cv::Mat sim;
    if (Result<> s = similarityImage(frame, colors, c, sim); !s) {
      return s.error();
    }
    combined = cv::max(combined, sim);
    cv::Mat big;
    cv::resize(sim, big, full, 0, 0, cv::INTER_NEAREST);
    if (Result<> s = write(base + "_sim_" + colors.color(c).name + ".png", big, written); !s) {
      return s.error();
    }
  }
  cv::Mat bigCombined;
  cv::resize(combined, bigCombined, full, 0, 0, cv::INTER_NEAREST);
  if (Result<> s = write(base + "_similarity.png", bigCombined, written); !s) {
    return s.error();
  }

  if (Result<> s = engine.analyse(frame); !s) {
    return Error{s.error().code, "vision debug: " + s.error().message};
  }
  cv::Mat gray;
  cv::normalize(frame.y, gray, 0, 180, cv::NORM_MINMAX);  // stretched but dimmed luma: dark scenes stay readable
  cv::cvtColor(gray, gray, cv::COLOR_GRAY2BGR);
  cv::Mat regionsImg = gray.clone();
  for (const Region& r : engine.regions()) {
    const cv::Scalar col = hueColor(colors.color(r.color).angle);
    const cv::Point p(static_cast<int>(std::lround(r.x)), static_cast<int>(std::lround(r.y)));
    cv::circle(regionsImg, p, static_cast<int>(std::sqrt(r.area / 3.14159)), col, 2);
    cv::drawMarker(regionsImg, p, col, cv::MARKER_CROSS, 12, 2);
    char text[96];
    std::snprintf(text, sizeof text, "%s (%.1f, %.1f) %.0fpx", colors.color(r.color).name.c_str(), r.x, r.y, r.area);
    cv::putText(regionsImg, text, p + cv::Point(8, -8), cv::FONT_HERSHEY_SIMPLEX, 0.4, col, 1);
  }
  if (Result<> s = write(base + "_regions.png", regionsImg, written); !s) {
    return s.error();
  }

  cv::Mat matchImg = gray.clone();
  const auto& rank = engine.ranking();
  int line = 0;
  cv::Mat band = matchImg(cv::Rect(0, 0, matchImg.cols, std::min(matchImg.rows, 8 + 16 * static_cast<int>(rank.size()))));
  band *= 0.4;  // darkened, not hidden, behind the scoreboard
  for (const DeviceMatch& m : rank) {  // the scoreboard: every device and its LSE
    char text[128];
    const std::string& name = engine.matcher().model(m.model).device;
    if (m.found) {
      std::snprintf(text, sizeof text, "%s: LSE %.2f px (limit %.2f)%s", name.c_str(), m.fit.lse,
                    engine.matcher().lseLimit(m.model), m.accepted ? "" : ": rejected");
    } else {
      if (m.missingColor >= 0) {
        std::snprintf(text, sizeof text, "%s: not seen (too few %s regions)", name.c_str(),
                      colors.color(m.missingColor).name.c_str());
      } else {
        std::snprintf(text, sizeof text, "%s: no plausible assignment (all rotate > %.0f deg)", name.c_str(),
                      engine.params().match.maxRotation * 180.0 / 3.14159265358979);
      }
    }
    const cv::Scalar ink = line == 0 ? cv::Scalar(0, 255, 0) : cv::Scalar(0, 200, 255);
    cv::putText(matchImg, text, cv::Point(8, 18 + 16 * line), cv::FONT_HERSHEY_SIMPLEX, 0.45, ink, 1);
    ++line;
  }
  if (!rank.empty() && rank.front().found) {
    const DeviceMatch& best = rank.front();
    const Model& model = engine.matcher().model(best.model);
    for (std::size_t i = 0; i < model.points.size(); ++i) {
      const ModelPoint& mp = model.points[i];
      const Eigen::Vector2d q = engine.matcher().project(best.fit, mp.x, mp.y);
      const Region& r = engine.regions()[static_cast<std::size_t>(best.assignment[i])];
      const cv::Point pq(static_cast<int>(std::lround(q.x())), static_cast<int>(std::lround(q.y())));
      const cv::Point pr(static_cast<int>(std::lround(r.x)), static_cast<int>(std::lround(r.y)));
      cv::circle(matchImg, pq, 10, hueColor(colors.color(r.color).angle), 2);
      cv::line(matchImg, pq, pr, cv::Scalar(255, 255, 255), 1);
      cv::drawMarker(matchImg, pr, cv::Scalar(255, 255, 255), cv::MARKER_TILTED_CROSS, 8, 1);
    }
    for (std::size_t i = 0; i < model.slots.size(); ++i) {  // racks: where the slots are expected
      const Eigen::Vector2d q = engine.matcher().project(best.fit, model.slots[i].x, model.slots[i].y);
      const cv::Point pq(static_cast<int>(std::lround(q.x())), static_cast<int>(std::lround(q.y())));
      cv::rectangle(matchImg, pq - cv::Point(8, 8), pq + cv::Point(8, 8), cv::Scalar(255, 255, 255), 1);
      cv::putText(matchImg, std::to_string(i), pq + cv::Point(10, 4), cv::FONT_HERSHEY_SIMPLEX, 0.4,
                  cv::Scalar(255, 255, 255), 1);
    }
  }
  if (Result<> s = write(base + "_match.png", matchImg, written); !s) {
    return s.error();
  }
  return written;
}

}  // namespace labseq::vision
