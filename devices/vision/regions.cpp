#include "devices/vision/regions.hpp"

#include <algorithm>

namespace labseq::vision {

Result<> similarityImage(const YuvFrame& frame, const ColorSet& colors, int color, cv::Mat& out) {
  if (Result<> s = validate(frame); !s) {
    return s;
  }
  if (color < 0 || color >= colors.size()) {
    return Error{ErrorCode::Invalid, "no color with index " + std::to_string(color)};
  }
  // The same per-frame similarity as RegionFinder (with the paper's normalisation it depends on the frame).
  std::vector<std::uint16_t> index;
  index.reserve(frame.u.total());
  for (int r = 0; r < frame.u.rows; ++r) {
    const std::uint8_t* u = frame.u.ptr<std::uint8_t>(r);
    const std::uint8_t* v = frame.v.ptr<std::uint8_t>(r);
    for (int c = 0; c < frame.u.cols; ++c) {
      index.push_back(static_cast<std::uint16_t>(ColorSet::lutIndex(u[c], v[c])));
    }
  }
  out.create(frame.u.size(), CV_8UC1);
  (void)colors.similarities(color, index.data(), index.size(), out.ptr<std::uint8_t>(0));
  return {};
}

RegionFinder::RegionFinder(const ColorSet& colors, RegionParams params) : colors_(colors), params_(params) {}

void RegionFinder::prepare(int cw, int ch) {
  if (cw == cw_ && ch == ch_) {
    return;
  }
  cw_ = cw;
  ch_ = ch;
  const auto n = static_cast<std::size_t>(cw) * static_cast<std::size_t>(ch);
  index_.assign(n, 0);
  sim_.assign(n, 0);
  // Every push is a run start in a row adjacent to a filled span: at most one per pixel and side.
  stack_.assign(2 * n + 4, Span{0, 0});
}

Result<> RegionFinder::find(const YuvFrame& frame, std::vector<Region>& out) {
  out.clear();
  if (Result<> s = validate(frame); !s) {
    return s;
  }
  prepare(frame.u.cols, frame.u.rows);
  out.reserve(static_cast<std::size_t>(colors_.size() * params_.maxRegionsPerColor));  // no-op after warm-up
  for (int r = 0; r < ch_; ++r) {
    const std::uint8_t* u = frame.u.ptr<std::uint8_t>(r);
    const std::uint8_t* v = frame.v.ptr<std::uint8_t>(r);
    std::uint16_t* idx = index_.data() + static_cast<std::size_t>(r) * static_cast<std::size_t>(cw_);
    for (int c = 0; c < cw_; ++c) {
      idx[c] = static_cast<std::uint16_t>((u[c] << 8) | v[c]);
    }
  }
  const std::size_t n = index_.size();
  for (int color = 0; color < colors_.size(); ++color) {
    const std::uint8_t best = colors_.similarities(color, index_.data(), n, sim_.data());
    if (best >= params_.minPeak) {
      growAll(color, best, out);
    }
  }
  return {};
}

void RegionFinder::growAll(int color, std::uint8_t best, std::vector<Region>& out) {
  const auto seed = static_cast<std::uint8_t>(std::max(1.0, params_.seedFraction * best));
  const auto grow = static_cast<std::uint8_t>(std::max(1.0, params_.growFraction * best));
  const std::size_t first = out.size();
  for (int r = 0; r < ch_; ++r) {
    std::uint8_t* row = sim_.data() + static_cast<std::size_t>(r) * static_cast<std::size_t>(cw_);
    for (int c = 0; c < cw_; ++c) {
      if (row[c] < seed) {
        continue;
      }
      Region region;
      region.color = color;
      const bool inside = fill(sim_.data(), c, r, grow, region);
      if (!inside || region.area < params_.minArea) {
        continue;
      }
      const std::size_t count = out.size() - first;
      if (count < static_cast<std::size_t>(params_.maxRegionsPerColor)) {
        out.push_back(region);
        continue;
      }
      auto smallest = std::min_element(out.begin() + static_cast<std::ptrdiff_t>(first), out.end(),
                                       [](const Region& a, const Region& b) { return a.area < b.area; });
      if (smallest->area < region.area) {
        *smallest = region;
      }
    }
  }
}

// Scanline seed fill over pixels >= grow; visited pixels are zeroed so they are taken only once.
// Returns false when the region touches the image border.
bool RegionFinder::fill(std::uint8_t* sim, int seedX, int seedY, std::uint8_t grow, Region& region) {
  double sw = 0.0;
  double sx = 0.0;
  double sy = 0.0;
  long count = 0;
  std::uint8_t peak = 0;
  bool inside = true;
  std::size_t top = 0;
  stack_[top++] = Span{seedX, seedY};
  const auto at = [&](int x, int y) -> std::uint8_t& {
    return sim[static_cast<std::size_t>(y) * static_cast<std::size_t>(cw_) + static_cast<std::size_t>(x)];
  };
  while (top > 0) {
    const Span s = stack_[--top];
    if (at(s.x, s.y) < grow) {
      continue;  // already taken through another span
    }
    int xl = s.x;
    int xr = s.x;
    while (xl > 0 && at(xl - 1, s.y) >= grow) {
      --xl;
    }
    while (xr < cw_ - 1 && at(xr + 1, s.y) >= grow) {
      ++xr;
    }
    if (xl == 0 || xr == cw_ - 1 || s.y == 0 || s.y == ch_ - 1) {
      inside = false;
    }
    double rowWeight = 0.0;
    for (int x = xl; x <= xr; ++x) {
      std::uint8_t& p = at(x, s.y);
      const double w = p;
      peak = std::max(peak, p);
      rowWeight += w;
      sx += w * x;
      p = 0;
    }
    sw += rowWeight;
    sy += rowWeight * s.y;
    count += xr - xl + 1;
    for (int ny = s.y - 1; ny <= s.y + 1; ny += 2) {
      if (ny < 0 || ny >= ch_) {
        continue;
      }
      bool inRun = false;
      for (int x = xl; x <= xr; ++x) {
        const bool on = at(x, ny) >= grow;
        if (on && !inRun && top < stack_.size()) {
          stack_[top++] = Span{x, ny};
        }
        inRun = on;
      }
    }
  }
  region.x = 2.0 * sx / sw + 0.5;
  region.y = 2.0 * sy / sw + 0.5;
  region.area = 4.0 * static_cast<double>(count);
  region.peak = peak;
  return inside;
}

}  // namespace labseq::vision
