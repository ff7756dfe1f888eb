#include "devices/lab/report.hpp"

#include <filesystem>
#include <fstream>

#include "devices/lab/quantity.hpp"
#include "devices/lab/report_pictures.hpp"
#include "devices/platform/dry_run.hpp"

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

std::string esc(const std::string& s) { return escapeXml(s); }

constexpr double kDeg = 57.29577951308232;  // deg per rad

// The vision command of the timeline that made a snapshot: the one of its kind running at its time
// (a command may start at the instant the previous one's last look ends).
const TimelineEntry* lookCommand(const RunResult& run, const Snapshot& sn) {
  auto ofKind = [&](const std::string& c) {
    if (sn.what == "model") return c == "centermodel" || c == "confirmmodel";
    if (sn.what == "region") return c == "centerregion";
    return sn.what == "slot" && c == "selectslot";
  };
  const TimelineEntry* found = nullptr;
  for (const auto& e : run.timeline)
    if (ofKind(e.command) && e.start <= sn.time + 1e-9 && sn.time <= e.end + 1e-9) found = &e;
  return found;
}

std::string scanLine(const ScanRecord& s) {
  return esc(s.tube) + " (read by " + esc(s.device) + " after " + std::to_string(s.tries) + (s.tries == 1 ? " try" : " tries") + "; " +
         (s.content.empty() ? std::string("empty") : "holds " + esc(s.content)) + ")";
}

}  // namespace

bool prepareReportDir(const std::string& dir, std::string& why) { return makeDir(dir, why) && makeDir(dir + "/snapshots", why); }

bool writeReport(const std::string& dir, World& world, const RunResult& run, std::string& why) {
  SimRobot& robot = world.robot();
  const MapPicture map = mapPicture(robot.map(), &robot.planner(), robot.drives());
  {
    std::ofstream svg(dir + "/platform.svg");
    if (!(svg << map.svg)) {
      why = "cannot write " + dir + "/platform.svg";
      return false;
    }
  }
  std::ofstream html(dir + "/index.html");
  if (!html) {
    why = "cannot write " + dir + "/index.html";
    return false;
  }
  html << "<!doctype html><html><head><meta charset='utf-8'><title>labseq dry run</title>"
          "<style>body{font-family:sans-serif;margin:2em;max-width:1000px}td,th{padding:2px 8px;text-align:left}"
          "td.n{text-align:right}pre{background:#f4f4f4;padding:8px}figure{display:inline-block;margin:4px;width:320px;vertical-align:top}"
          "figcaption{font-size:12px}</style></head><body>\n";
  html << "<h1>Dry run: " << (run.ok ? "succeeded" : "FAILED") << "</h1>\n";
  html << "<p>Simulated " << formatFixed(run.simSeconds, 1) << " s in " << formatFixed(run.wallSeconds, 2) << " s wall time ("
       << (run.wallSeconds > 0 ? formatSignificant(run.simSeconds / run.wallSeconds, 3) : std::string("0")) << "x faster than real time).</p>\n";
  if (!run.ok) html << "<p><b>Failed in " << esc(run.where) << ":</b> " << esc(run.error) << "</p>\n";
  html << "<h2>Timeline</h2>\n" << timelinePicture(run);

  html << "<h2>Operator messages</h2>\n";
  if (robot.operatorMessages().empty()) html << "<p>The scripts sent no message.</p>\n";
  else {
    html << "<table class='messages'><tr><th>time s</th><th>message</th></tr>\n";
    for (const auto& m : robot.operatorMessages())
      html << "<tr><td class='n'>" << formatFixed(m.time, 1) << "</td><td>" << esc(m.text) << "</td></tr>\n";
    html << "</table>\n";
  }

  html << "<h2>Final state</h2><pre>" << esc(world.describeState()) << "\n\n" << esc(robot.deviceSummary()) << "</pre>\n";
  html << "<h2>Inventory</h2><p>The robot's inventory (from " << esc(robot.inventoryOrigin())
       << ", kept current by sample tracking) against the simulated lab:</p><pre>" << esc(robot.inventoryReport()) << "</pre>\n";
  const auto& s = robot.sample();
  html << "<h2>Sample record</h2><table class='sample'><tr><th>sample tube</th><td>" << (s.sampled ? esc(s.sampleTube) : "-")
       << "</td></tr><tr><th>centrifuged</th><td>" << formatFixed(s.spunSeconds, 0) << " s</td></tr><tr><th>CEDEX</th><td>"
       << (s.cedexTube.empty() ? "no tube" : esc(s.cedexTube));
  if (s.counted) html << ": " << formatSignificant(s.cellCount, 3) << " cells/ml, viability " << formatFixed(s.viability, 1) << " %";
  else html << " (no count)";
  html << "</td></tr>\n";
  // The supernatant tube is the scanned tube that holds supernatant; a scan of any other tube is
  // shown as what it is.
  std::string supernatant = "-";
  for (const auto& sc : robot.scans())
    if (sc.content == "supernatant") supernatant = esc(sc.tube);
  html << "<tr><th>supernatant tube</th><td>" << supernatant << "</td></tr>\n";
  for (const auto& sc : robot.scans()) html << "<tr><th>scanned tube</th><td>" << scanLine(sc) << "</td></tr>\n";
  html << "<tr><th>fridge</th><td>" << (s.fridgePlace.empty() ? "-" : esc(s.fridgePlace)) << "</td></tr></table>\n";

  html << "<h2>Platform</h2><p>The drives on the lab map (legend and scale below it).</p><img src='platform.svg' style='max-width:100%'>\n";
  html << "<table class='drives'><tr><th>drive</th><th>start s</th><th>end s</th><th>reported deviation dx, dy (mm), dphi (deg)</th></tr>\n";
  for (const auto& d : robot.drives())
    html << "<tr><td>" << esc(d.target) << "</td><td class='n'>" << formatFixed(d.start, 1) << "</td><td class='n'>" << formatFixed(d.end, 1)
         << "</td><td>" << formatFixed(d.dx * 1e3, 1) << ", " << formatFixed(d.dy * 1e3, 1) << ", " << formatFixed(d.dphi * kDeg, 2) << "</td></tr>\n";
  html << "</table>\n<h2>Arm motions per action</h2>\n"
          "<p>The tool centre's path of every motion, in the arm base frame. The margin is the closest any joint comes to its limit in the "
          "action's own motions; the park pose keeps joint "
       << robot.parkJoint() << " " << formatFixed(robot.parkJointMargin() * kDeg, 1)
       << " deg from its limit, and an approach from it or a retreat to it counts only where it comes closer elsewhere.</p>\n";
  for (const auto& a : run.actions) {
    std::vector<const ArmMotionRecord*> ms;
    const ArmMotionRecord* closest = nullptr;
    for (const auto& m : robot.armMotions())
      if (m.start >= a.start && m.start <= a.end) {
        ms.push_back(&m);
        if (m.planned && !m.atPark && (!closest || m.jointMargin < closest->jointMargin)) closest = &m;
      }
    if (ms.empty()) continue;
    html << "<h3>" << esc(a.name) << "</h3><p class='margin'>" << ms.size() << " motions; smallest joint-limit margin ";
    if (closest) html << formatFixed(closest->jointMargin * kDeg, 1) << " deg (joint " << closest->joint << ", " << esc(closest->kind) << ")";
    else html << formatFixed(robot.parkJointMargin() * kDeg, 1) << " deg (joint " << robot.parkJoint() << ", in the park pose)";
    html << "</p>\n" << armPicture(ms);
  }
  html << "<h2>Vision snapshots</h2>\n<p>Circles: the regions the vision engine found, in their color; white crosses: the wanted model's "
          "points where the match put them; dashed ring: the centred region or the chosen slot.</p>\n";
  for (const auto& sn : robot.snapshots()) {
    const std::string rel = "snapshots/" + sn.file.substr(sn.file.rfind('/') + 1);
    const TimelineEntry* cmd = lookCommand(run, sn);
    html << "<figure>" << snapshotPicture(sn, rel) << "<figcaption>" << formatFixed(sn.time, 1) << " s: <b>"
         << (cmd ? esc(cmd->command) : sn.what + " look") << " " << esc(sn.device) << "</b>";
    if (cmd) html << " (" << esc(cmd->file.substr(cmd->file.rfind('/') + 1)) << ":" << cmd->line << ")";
    html << (sn.ok ? ": " : ": <b>refused</b>: ") << esc(sn.result) << ", " << sn.regions.size() << " regions</figcaption></figure>\n";
  }
  html << "<h2>Events</h2><pre>";
  for (const auto& e : robot.events()) html << esc(e) << "\n";
  html << "</pre></body></html>\n";
  if (!html) {
    why = "error writing " + dir + "/index.html";
    return false;
  }
  return true;
}

}  // namespace labseq::lab
