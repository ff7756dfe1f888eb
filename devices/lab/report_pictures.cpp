#include "devices/lab/report_pictures.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "devices/lab/quantity.hpp"
#include "devices/platform/map.hpp"
#include "devices/platform/planner.hpp"

namespace labseq::lab {

namespace {

constexpr double kCharWidth = 7.2;  // px: an average character of 12 px sans-serif (0.6 em)
constexpr double kTextHeight = 15;  // px: one line of 12 px text

std::string px(double v) { return formatFixed(v, 1); }

TextBox textBox(double x, double y, const std::string& text) { return {x, y, kCharWidth * static_cast<double>(text.size()) + 4, kTextHeight, text}; }

// A text with a white background, its box's top-left corner at (x, y).
void writeText(std::ostringstream& o, const TextBox& b, const char* style) {
  o << "<rect x='" << px(b.x) << "' y='" << px(b.y) << "' width='" << px(b.w) << "' height='" << px(b.h)
    << "' fill='white' fill-opacity='0.85'/><text x='" << px(b.x + 2) << "' y='" << px(b.y + b.h - 4) << "' " << style << ">"
    << escapeXml(b.text) << "</text>\n";
}

double overlapArea(const TextBox& a, const TextBox& b) {
  const double w = std::min(a.x + a.w, b.x + b.w) - std::max(a.x, b.x), h = std::min(a.y + a.h, b.y + b.h) - std::max(a.y, b.y);
  return w > 0 && h > 0 ? w * h : 0;
}

// A 1-2-5 length (m) near `target` metres, for scale bars.
double niceLength(double target) {
  const double p = std::pow(10.0, std::floor(std::log10(target)));
  for (double f : {1.0, 2.0, 5.0})
    if (f * p >= target * 0.7) return f * p;
  return 10 * p;
}

std::string lengthLabel(double m) { return m >= 1 ? formatSignificant(m, 1) + " m" : formatSignificant(m * 100, 1) + " cm"; }  // 1-2-5 lengths

}  // namespace

bool overlap(const TextBox& a, const TextBox& b) { return overlapArea(a, b) > 0; }

std::string escapeXml(const std::string& s) {
  std::string o;
  for (char c : s) {
    if (c == '<') o += "&lt;";
    else if (c == '>') o += "&gt;";
    else if (c == '&') o += "&amp;";
    else if (c == '\'') o += "&#39;";
    else o += c;
  }
  return o;
}

MapPicture mapPicture(const platform::Map& map, const platform::Planner* planner, const std::vector<PlatformRecord>& drives) {
  platform::Box box;
  for (const auto& ob : map.obstacles())
    for (const auto& v : ob.polygon) box.add(v);
  if (planner)
    for (const auto& p : planner->expanded())
      for (const auto& v : p) box.add(v);
  for (const auto& d : drives)
    for (const auto& [x, y] : d.path) box.add({x, y});
  if (box.lo.x() > box.hi.x()) box = {{0, 0}, {1, 1}};
  box.lo -= platform::Vec2(0.2, 0.2);
  box.hi += platform::Vec2(0.2, 0.2);
  const double s = 100;  // px per m
  auto X = [&](double x) { return (x - box.lo.x()) * s; };
  auto Y = [&](double y) { return (box.hi.y() - y) * s; };
  MapPicture pic;
  pic.width = (box.hi.x() - box.lo.x()) * s;
  const double mapH = (box.hi.y() - box.lo.y()) * s;

  std::ostringstream o;
  auto polygon = [&](const platform::Polygon& p, const char* style) {
    o << "<polygon points='";
    for (const auto& v : p) o << px(X(v.x())) << "," << px(Y(v.y())) << " ";
    o << "' style='" << style << "'/>\n";
  };
  auto polyline = [&](const std::vector<std::pair<double, double>>& p, const char* style) {
    if (p.size() < 2) return;
    o << "<polyline points='";
    for (const auto& [x, y] : p) o << px(X(x)) << "," << px(Y(y)) << " ";
    o << "' style='fill:none;" << style << "'/>\n";
  };
  const char* kExpanded = "fill:#dde6f5;stroke:#8aa3d1;stroke-width:1";
  const char* kObstacle = "fill:#555;stroke:#222;stroke-width:1";
  const char* kPath = "stroke:#d00;stroke-width:2";
  const char* kTruth = "stroke:#000;stroke-width:1";
  const char* kEstimate = "stroke:#07f;stroke-width:1;stroke-dasharray:4,2";
  if (planner)
    for (const auto& p : planner->expanded()) polygon(p, kExpanded);
  for (const auto& ob : map.obstacles()) polygon(ob.polygon, kObstacle);
  for (const auto& r : map.reflectors())
    o << "<circle cx='" << px(X(r.position.x())) << "' cy='" << px(Y(r.position.y())) << "' r='4' style='fill:#f0c000;stroke:#806000'/>\n";
  for (const auto& d : drives) polyline(d.path, kPath);
  for (const auto& d : drives) polyline(d.truth, kTruth);
  for (const auto& d : drives) polyline(d.estimate, kEstimate);

  // Stations: a ring and a heading line; the markers are kept free of labels.
  std::vector<TextBox> blocked;
  for (const auto& st : map.stations()) {
    const double cx = X(st.pose.x), cy = Y(st.pose.y), hx = cx + 25 * std::cos(st.pose.phi), hy = cy - 25 * std::sin(st.pose.phi);
    o << "<circle cx='" << px(cx) << "' cy='" << px(cy) << "' r='5' style='fill:none;stroke:#090;stroke-width:2'/><line x1='" << px(cx) << "' y1='"
      << px(cy) << "' x2='" << px(hx) << "' y2='" << px(hy) << "' style='stroke:#090;stroke-width:2'/>\n";
    blocked.push_back({cx - 7, cy - 7, 14, 14, ""});
    blocked.push_back({std::min(cx, hx) - 3, std::min(cy, hy) - 3, std::abs(hx - cx) + 6, std::abs(hy - cy) + 6, ""});
  }
  // Station labels: the first of the places around the marker that overlaps nothing placed yet
  // (or, if all do, the one overlapping least), inside the map.
  for (const auto& st : map.stations()) {
    const double cx = X(st.pose.x), cy = Y(st.pose.y);
    const TextBox size = textBox(0, 0, st.name);
    TextBox best;
    double bestCost = 1e300;
    for (double r : {9.0, 24.0, 40.0})
      for (auto [fx, fy] : {std::pair{0.0, -0.5}, {-1.0, -0.5}, {-0.5, -1.0}, {-0.5, 0.0}, {0.0, -1.0}, {-1.0, -1.0}, {0.0, 0.0}, {-1.0, 0.0}}) {
        // fx, fy: which corner of the box is next to the marker (0: left/top edge at +r, -1: right/bottom edge at -r)
        TextBox b = size;
        b.x = cx + (fx == 0 ? r : fx == -1 ? -r - b.w : -b.w / 2);
        b.y = cy + (fy == 0 ? r : fy == -1 ? -r - b.h : -b.h / 2);
        if (bestCost == 0) break;
        double cost = 0;
        if (b.x < 0 || b.y < 0 || b.x + b.w > pic.width || b.y + b.h > mapH) cost += 1e6;
        for (const auto& o2 : blocked) cost += overlapArea(b, o2);
        for (const auto& o2 : pic.texts) cost += 10 * overlapArea(b, o2);
        if (cost < bestCost) {
          bestCost = cost;
          best = b;
        }
      }
    // a label pushed away from its marker gets a leader line to the box's nearest point
    const double nx = std::clamp(cx, best.x, best.x + best.w), ny = std::clamp(cy, best.y, best.y + best.h);
    if (std::hypot(nx - cx, ny - cy) > 12)
      o << "<line x1='" << px(cx) << "' y1='" << px(cy) << "' x2='" << px(nx) << "' y2='" << px(ny) << "' style='stroke:#060;stroke-width:0.8'/>\n";
    pic.texts.push_back(best);
  }
  for (const auto& t : pic.texts) writeText(o, t, "style='font:12px sans-serif;fill:#060'");

  // Legend and scale below the map.
  struct Entry {
    std::string glyph, text;
  };
  const std::vector<Entry> entries = {
      {"<line x1='0' y1='0' x2='24' y2='0' style='" + std::string(kPath) + "'/>", "planned path"},
      {"<line x1='0' y1='0' x2='24' y2='0' style='" + std::string(kTruth) + "'/>", "true trajectory"},
      {"<line x1='0' y1='0' x2='24' y2='0' style='" + std::string(kEstimate) + "'/>", "estimated trajectory (EKF)"},
      {"<rect x='4' y='-6' width='16' height='12' style='" + std::string(kObstacle) + "'/>", "obstacle"},
      {"<rect x='4' y='-6' width='16' height='12' style='" + std::string(kExpanded) + "'/>", "obstacle grown by the platform radius"},
      {"<circle cx='12' cy='0' r='4' style='fill:#f0c000;stroke:#806000'/>", "reflector"},
      {"<circle cx='6' cy='0' r='5' style='fill:none;stroke:#090;stroke-width:2'/><line x1='6' y1='0' x2='24' y2='0' style='stroke:#090;stroke-width:2'/>",
       "station and heading"},
  };
  double lx = 10, ly = mapH + 12;
  o << "<g class='legend'>\n";
  for (const Entry& e : entries) {
    TextBox b = textBox(lx + 30, ly, e.text);
    if (b.x + b.w > pic.width - 10) {
      lx = 10;
      ly += 22;
      b = textBox(lx + 30, ly, e.text);
    }
    o << "<g transform='translate(" << px(lx) << "," << px(ly + kTextHeight / 2) << ")'>" << e.glyph << "</g>";
    writeText(o, b, "style='font:12px sans-serif'");
    pic.texts.push_back(b);
    lx = b.x + b.w + 16;
  }
  o << "</g>\n";
  const double bar = niceLength(1.0) * s;
  ly += 30;
  o << "<g class='scale'><line x1='10' y1='" << px(ly + 8) << "' x2='" << px(10 + bar) << "' y2='" << px(ly + 8)
    << "' style='stroke:#000;stroke-width:3'/><line x1='10' y1='" << px(ly + 3) << "' x2='10' y2='" << px(ly + 13)
    << "' style='stroke:#000'/><line x1='" << px(10 + bar) << "' y1='" << px(ly + 3) << "' x2='" << px(10 + bar) << "' y2='" << px(ly + 13)
    << "' style='stroke:#000'/>";
  const TextBox scaleText = textBox(16 + bar, ly, lengthLabel(niceLength(1.0)));
  writeText(o, scaleText, "style='font:12px sans-serif'");
  o << "</g>\n";
  pic.texts.push_back(scaleText);
  pic.height = ly + 24;

  std::ostringstream svg;
  svg << "<svg xmlns='http://www.w3.org/2000/svg' width='" << px(pic.width) << "' height='" << px(pic.height) << "' viewBox='0 0 " << px(pic.width)
      << " " << px(pic.height) << "'>\n<rect width='100%' height='100%' fill='white'/>\n" << o.str() << "</svg>\n";
  pic.svg = svg.str();
  return pic;
}

std::string armPicture(const std::vector<const ArmMotionRecord*>& motions) {
  constexpr double kPanelW = 370, kPanelH = 300, kTop = 20, kPad = 24, kGap = 10;
  // bounds of both views, the arm base included
  double x0 = 0, x1 = 0, y0 = 0, y1 = 0, z0 = 0, z1 = 0;
  for (const ArmMotionRecord* m : motions)
    for (const auto& p : m->tcp) {
      x0 = std::min(x0, p.x()), x1 = std::max(x1, p.x());
      y0 = std::min(y0, p.y()), y1 = std::max(y1, p.y());
      z0 = std::min(z0, p.z()), z1 = std::max(z1, p.z());
    }
  const double span = std::max({x1 - x0, y1 - y0, z1 - z0, 0.05});
  const double inner = std::min(kPanelW, kPanelH) - 2 * kPad;
  const double s = inner / span;  // px per m, the same in both views
  // each view centred in its panel; screen y grows downwards
  const double tx = (kPanelW - s * (x1 - x0)) / 2 - s * x0;
  const double topY = kTop + (kPanelH - s * (y1 - y0)) / 2 + s * y1;
  const double sideY = kTop + (kPanelH - s * (z1 - z0)) / 2 + s * z1;
  const double sx = kPanelW + kGap + tx;
  std::ostringstream o;
  const double width = 2 * kPanelW + kGap, height = kTop + kPanelH + 4;
  o << "<svg xmlns='http://www.w3.org/2000/svg' width='" << px(width) << "' height='" << px(height) << "' viewBox='0 0 " << px(width) << " " << px(height)
    << "' font-family='sans-serif' font-size='11'>\n";
  o << "<text x='5' y='13'>top view (x forward, y left)</text><text x='" << px(kPanelW + kGap + 5) << "' y='13'>side view (x forward, z up)</text>\n";
  o << "<rect x='0.5' y='" << kTop << "' width='" << kPanelW - 1 << "' height='" << kPanelH << "' fill='none' stroke='#ccc'/><rect x='"
    << px(kPanelW + kGap + 0.5) << "' y='" << kTop << "' width='" << kPanelW - 1 << "' height='" << kPanelH << "' fill='none' stroke='#ccc'/>\n";
  o << "<circle cx='" << px(tx) << "' cy='" << px(topY) << "' r='4' fill='black'><title>arm base</title></circle><circle cx='" << px(sx) << "' cy='"
    << px(sideY) << "' r='4' fill='black'><title>arm base</title></circle>\n";
  const char* colors[] = {"#d62728", "#1f77b4", "#2ca02c", "#ff7f0e", "#9467bd", "#8c564b", "#e377c2", "#17becf"};
  int k = 0;
  for (const ArmMotionRecord* m : motions) {
    if (m->tcp.size() < 2) continue;
    const char* c = colors[k++ % 8];
    o << "<polyline class='tcp' fill='none' stroke='" << c << "' points='";
    for (const auto& p : m->tcp) o << px(tx + s * p.x()) << "," << px(topY - s * p.y()) << " ";
    o << "'><title>" << escapeXml(m->kind) << "</title></polyline>\n";
    o << "<polyline class='tcp' fill='none' stroke='" << c << "' points='";
    for (const auto& p : m->tcp) o << px(sx + s * p.x()) << "," << px(sideY - s * p.z()) << " ";
    o << "'><title>" << escapeXml(m->kind) << "</title></polyline>\n";
  }
  // scale bar in each panel's bottom-left corner
  const double len = niceLength(span / 4);
  for (double left : {8.0, kPanelW + kGap + 8}) {
    const double y = kTop + kPanelH - 8;
    o << "<line x1='" << px(left) << "' y1='" << px(y) << "' x2='" << px(left + s * len) << "' y2='" << px(y)
      << "' stroke='black' stroke-width='2'/><text x='" << px(left + s * len + 4) << "' y='" << px(y + 4) << "'>" << lengthLabel(len) << "</text>\n";
  }
  o << "</svg>\n";
  return o.str();
}

std::string timelinePicture(const RunResult& r) {
  std::ostringstream o;
  const double total = std::max(1.0, r.simSeconds);
  const double rowH = 16, width = 900, left = 190;
  const double h = static_cast<double>(r.actions.size()) * rowH + 30;
  o << "<svg xmlns='http://www.w3.org/2000/svg' width='" << px(width + 20) << "' height='" << px(h) << "' viewBox='0 0 " << px(width + 20) << " " << px(h)
    << "' font-family='sans-serif' font-size='11'>\n";
  auto at = [&](double t) { return left + (width - left) * t / total; };
  for (std::size_t i = 0; i < r.actions.size(); ++i) {
    const auto& a = r.actions[i];
    const double y = static_cast<double>(i) * rowH + 4;
    o << "<text x='4' y='" << px(y + 11) << "'>" << i + 1 << " " << escapeXml(a.name) << "</text>";
    o << "<rect x='" << px(at(a.start)) << "' y='" << px(y) << "' width='" << px(std::max(1.0, at(a.end) - at(a.start))) << "' height='" << rowH - 4
      << "' fill='" << (a.ok ? "#4a90d9" : "#d94a4a") << "'><title>" << escapeXml(a.name) << ": " << formatFixed(a.start, 1) << " - "
      << formatFixed(a.end, 1) << " s</title></rect>\n";
  }
  const double y = static_cast<double>(r.actions.size()) * rowH + 18;
  for (int t = 0; t <= static_cast<int>(total); t += 60) o << "<text x='" << px(at(t)) << "' y='" << px(y) << "'>" << t / 60 << " min</text>";
  o << "</svg>\n";
  return o.str();
}

std::string snapshotPicture(const Snapshot& sn, const std::string& href) {
  const int w = sn.width > 0 ? sn.width : 640, h = sn.height > 0 ? sn.height : 480;
  std::ostringstream o;
  o << "<svg class='snapshot' xmlns='http://www.w3.org/2000/svg' width='320' height='" << 320 * h / w << "' viewBox='0 0 " << w << " " << h << "'>"
    << "<image href='" << escapeXml(href) << "' width='" << w << "' height='" << h << "'/>\n";
  for (const SnapshotRegion& g : sn.regions)
    o << "<circle class='region' cx='" << px(g.x) << "' cy='" << px(g.y) << "' r='" << px(std::sqrt(g.area / 3.14159265358979))
      << "' fill='none' stroke='" << escapeXml(g.color) << "' stroke-width='3'><title>" << escapeXml(g.color) << " region, "
      << formatSignificant(g.area, 3) << " px</title></circle>\n";
  for (const auto& p : sn.modelPoints)
    o << "<path class='model' d='M" << px(p.x() - 7) << "," << px(p.y() - 7) << " l14,14 m0,-14 l-14,14' stroke='white' stroke-width='3'/>\n";
  if (sn.target.x() >= 0)
    o << "<circle class='target' cx='" << px(sn.target.x()) << "' cy='" << px(sn.target.y()) << "' r='18' fill='none' stroke='white' stroke-width='2' "
      << "stroke-dasharray='6,4'/>\n";
  o << "</svg>";
  return o.str();
}

}  // namespace labseq::lab
