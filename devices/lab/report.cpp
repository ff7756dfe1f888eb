#include "devices/lab/report.hpp"

#include <sys/stat.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>

#include <filesystem>

#include "devices/platform/dry_run.hpp"
#include "devices/platform/svg.hpp"

namespace labseq::lab {

namespace {

// Creates the directory and any missing parents (`--report out/report` on a fresh clone).
bool makeDir(const std::string& d, std::string& why) {
  std::error_code ec;
  std::filesystem::create_directories(d, ec);
  if (!ec && std::filesystem::is_directory(d, ec)) return true;
  why = "cannot create " + d + ": " + (ec ? ec.message() : std::string("not a directory"));
  return false;
}

std::string esc(const std::string& s) {
  std::string o;
  for (char c : s) {
    if (c == '<') o += "&lt;";
    else if (c == '>') o += "&gt;";
    else if (c == '&') o += "&amp;";
    else o += c;
  }
  return o;
}

// Gantt-like bars of the actions over simulated time.
std::string timelineSvg(const RunResult& r) {
  std::ostringstream o;
  const double total = std::max(1.0, r.simSeconds);
  const int rowH = 16, width = 900, left = 190;
  const int h = static_cast<int>(r.actions.size()) * rowH + 30;
  o << "<svg xmlns='http://www.w3.org/2000/svg' width='" << width + 20 << "' height='" << h << "' font-family='sans-serif' font-size='11'>\n";
  for (std::size_t i = 0; i < r.actions.size(); ++i) {
    const auto& a = r.actions[i];
    const double x0 = left + (width - left) * a.start / total, x1 = left + (width - left) * a.end / total;
    const int y = static_cast<int>(i) * rowH + 4;
    o << "<text x='4' y='" << y + 11 << "'>" << i + 1 << " " << esc(a.name) << "</text>";
    o << "<rect x='" << x0 << "' y='" << y << "' width='" << std::max(1.0, x1 - x0) << "' height='" << rowH - 4 << "' fill='"
      << (a.ok ? "#4a90d9" : "#d94a4a") << "'><title>" << esc(a.name) << ": " << a.start << " - " << a.end << " s</title></rect>\n";
  }
  const int y = static_cast<int>(r.actions.size()) * rowH + 18;
  for (int t = 0; t <= static_cast<int>(total); t += 60)
    o << "<text x='" << left + (width - left) * t / total << "' y='" << y << "'>" << t / 60 << " min</text>";
  o << "</svg>\n";
  return o.str();
}

// The TCP path of one action's arm motions: top view (x, y) and side view (x, z), arm base frame.
std::string armSvg(const std::vector<const ArmMotionRecord*>& motions) {
  std::ostringstream o;
  const double s = 400;  // px per m
  o << "<svg xmlns='http://www.w3.org/2000/svg' width='760' height='330' font-family='sans-serif' font-size='11'>\n";
  o << "<text x='5' y='12'>top view (x forward, y left)</text><text x='385' y='12'>side view (x forward, z up)</text>\n";
  o << "<rect x='0' y='16' width='370' height='310' fill='none' stroke='#ccc'/><rect x='380' y='16' width='370' height='310' fill='none' stroke='#ccc'/>\n";
  o << "<circle cx='40' cy='170' r='4' fill='black'/><circle cx='420' cy='300' r='4' fill='black'/>\n";
  const char* colors[] = {"#d62728", "#1f77b4", "#2ca02c", "#ff7f0e", "#9467bd", "#8c564b", "#e377c2", "#17becf"};
  int k = 0;
  for (const ArmMotionRecord* m : motions) {
    if (m->tcp.size() < 2) continue;
    const char* c = colors[k++ % 8];
    o << "<polyline fill='none' stroke='" << c << "' points='";
    for (const auto& p : m->tcp) o << 40 + s * p.x() << "," << 170 - s * p.y() << " ";
    o << "'><title>" << esc(m->kind) << "</title></polyline>\n";
    o << "<polyline fill='none' stroke='" << c << "' points='";
    for (const auto& p : m->tcp) o << 420 + s * p.x() << "," << 300 - s * p.z() << " ";
    o << "'><title>" << esc(m->kind) << "</title></polyline>\n";
  }
  o << "</svg>\n";
  return o.str();
}

}  // namespace

bool prepareReportDir(const std::string& dir, std::string& why) { return makeDir(dir, why) && makeDir(dir + "/snapshots", why); }

bool writeReport(const std::string& dir, World& world, const RunResult& run, std::string& why) {
  SimRobot& robot = world.robot();
  // the platform's paths on the map
  platform::SvgScene scene;
  scene.map = &robot.map();
  scene.planner = &robot.platformSim().platform.planner();
  scene.tangentGraph = false;
  for (const auto& d : robot.drives()) {
    platform::Path p;
    for (const auto& [x, y] : d.path) p.points.emplace_back(x, y);
    scene.paths.push_back(std::move(p));
    for (const auto& [x, y] : d.truth) scene.truth.push_back({x, y, 0});
    for (const auto& [x, y] : d.estimate) scene.estimate.push_back({x, y, 0});
  }
  if (auto st = platform::writeSvg(dir + "/platform.svg", scene); !st) {
    why = st.error().message;
    return false;
  }
  std::ofstream html(dir + "/index.html");
  if (!html) {
    why = "cannot write " + dir + "/index.html";
    return false;
  }
  html << "<!doctype html><html><head><meta charset='utf-8'><title>labseq dry run</title>"
          "<style>body{font-family:sans-serif;margin:2em;max-width:1000px}td,th{padding:2px 8px;text-align:left}"
          "pre{background:#f4f4f4;padding:8px}</style></head><body>\n";
  html << "<h1>Dry run: " << (run.ok ? "succeeded" : "FAILED") << "</h1>\n";
  html << "<p>Simulated " << run.simSeconds << " s in " << run.wallSeconds << " s wall time ("
       << (run.wallSeconds > 0 ? run.simSeconds / run.wallSeconds : 0) << "x).</p>\n";
  if (!run.ok) html << "<p><b>Failed in " << esc(run.where) << ":</b> " << esc(run.error) << "</p>\n";
  html << "<h2>Timeline</h2>\n" << timelineSvg(run);
  html << "<h2>Final state</h2><pre>" << esc(world.describeState()) << "\n\n" << esc(robot.deviceSummary()) << "</pre>\n";
  const auto& s = robot.sample();
  html << "<h2>Sample record</h2><table><tr><th>sample tube</th><td>" << esc(s.sampleTube) << "</td></tr><tr><th>centrifuged</th><td>"
       << s.spunSeconds << " s</td></tr><tr><th>CEDEX</th><td>" << esc(s.cedexTube) << (s.counted ? "" : " (no count)") << " "
       << (s.counted ? std::to_string(s.cellCount) + " cells/ml, viability " + std::to_string(s.viability) + " %" : std::string())
       << "</td></tr><tr><th>supernatant tube</th><td>" << esc(s.supernatantTube) << "</td></tr><tr><th>fridge</th><td>" << esc(s.fridgePlace)
       << "</td></tr></table>\n";
  html << "<h2>Platform</h2><p>Planned paths (lines), ground truth and estimate.</p><img src='platform.svg' style='max-width:100%'>\n";
  html << "<table><tr><th>drive</th><th>start s</th><th>end s</th><th>reported deviation dx, dy (mm), dphi (deg)</th></tr>\n";
  for (const auto& d : robot.drives())
    html << "<tr><td>" << esc(d.target) << "</td><td>" << d.start << "</td><td>" << d.end << "</td><td>" << d.dx * 1e3 << ", " << d.dy * 1e3
         << ", " << d.dphi * 57.29577951308232 << "</td></tr>\n";
  html << "</table>\n<h2>Arm motions per action</h2>\n";
  for (const auto& a : run.actions) {
    std::vector<const ArmMotionRecord*> ms;
    double margin = 1e9;
    for (const auto& m : robot.armMotions())
      if (m.start >= a.start && m.start <= a.end) {
        ms.push_back(&m);
        margin = std::min(margin, m.jointMargin);
      }
    if (ms.empty()) continue;
    html << "<h3>" << esc(a.name) << "</h3><p>" << ms.size() << " motions; smallest joint-limit margin " << margin * 57.29577951308232
         << " deg</p>\n" << armSvg(ms);
  }
  html << "<h2>Vision snapshots</h2>\n";
  for (const auto& sn : robot.snapshots()) {
    std::string rel = sn.file.substr(sn.file.rfind('/') + 1);
    html << "<figure style='display:inline-block'><img src='snapshots/" << esc(rel) << "' width='320'><figcaption>" << sn.time << " s: "
         << esc(sn.what) << " " << esc(sn.device) << "</figcaption></figure>\n";
  }
  html << "<h2>Events</h2><pre>";
  for (const auto& e : robot.events()) html << esc(e) << "\n";
  html << "</pre></body></html>\n";
  return true;
}

}  // namespace labseq::lab
