// The dry-run report (devices/lab/report.hpp): what a technician reads in index.html and platform.svg.
#include <doctest/doctest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <regex>
#include <set>
#include <sstream>

#include "devices/lab/quantity.hpp"
#include "devices/lab/report.hpp"
#include "devices/lab/report_pictures.hpp"
#include "devices/lab/world.hpp"
#include "devices/platform/dry_run.hpp"

using namespace labseq::lab;

namespace {

std::string readFile(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

int count(const std::string& text, const std::string& what) {
  int n = 0;
  for (std::size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

struct Report {
  std::unique_ptr<World> world;
  RunResult run;
  std::string html, map;
};

// A dry run of `function` with its report written to a fresh directory.
Report report(const std::string& name, const std::string& function, std::vector<std::string> roots = {"scripts", "stdlib"}) {
  const auto dir = std::filesystem::temp_directory_path() / ("labseq_test_report_" + name);
  std::filesystem::remove_all(dir);
  std::string why;
  REQUIRE_MESSAGE(prepareReportDir(dir.string(), why), why);
  LabOptions o;
  o.record = true;
  o.snapshotDir = (dir / "snapshots").string();
  Report r;
  r.world = std::make_unique<World>(o, roots);
  REQUIRE_MESSAGE(r.world->load(why), why);
  r.run = r.world->run(function);
  REQUIRE_MESSAGE(r.run.ok, r.run.error, " at ", r.run.where);
  REQUIRE_MESSAGE(writeReport(dir.string(), *r.world, r.run, why), why);
  r.html = readFile(dir / "index.html");
  r.map = readFile(dir / "platform.svg");
  return r;
}

// The full sequence's report, made once for the test cases that read it.
const Report& fullReport() {
  static const Report r = report("full", "SampleManagement");
  return r;
}

// Every `<svg ...>...</svg>` of a page that contains `marker`.
std::vector<std::string> svgsWith(const std::string& html, const std::string& marker) {
  std::vector<std::string> out;
  for (std::size_t at = html.find("<svg"); at != std::string::npos; at = html.find("<svg", at + 1)) {
    const std::size_t end = html.find("</svg>", at);
    const std::string svg = html.substr(at, end - at);
    if (svg.find(marker) != std::string::npos) out.push_back(svg);
  }
  return out;
}

}  // namespace

TEST_CASE("measured values are written with the digits they mean") {
  CHECK(formatFixed(-1.28156, 1) == "-1.3");
  CHECK(formatFixed(-0.04, 1) == "0.0");
  CHECK(formatFixed(623.04, 0) == "623");
  CHECK(formatSignificant(2415410.863804, 3) == "2.42 × 10⁶");
  CHECK(formatSignificant(93.2718, 3) == "93.3");
  CHECK(formatSignificant(99.96, 3) == "100");
  CHECK(formatSignificant(0.0123456, 2) == "0.012");
  CHECK(formatSignificant(99999.7, 3) == "1.00 × 10⁵");
}

TEST_CASE("the report rounds every number: no figure with more than three decimals") {
  const Report& r = fullReport();
  const std::regex longFraction("[0-9]\\.[0-9]{4,}");
  std::smatch m;
  CHECK_MESSAGE(!std::regex_search(r.html, m, longFraction), "index.html: ", m.str());
  CHECK_MESSAGE(!std::regex_search(r.map, m, longFraction), "platform.svg: ", m.str());
  CHECK(r.html.find(" × 10⁶ cells/ml, viability ") != std::string::npos);
}

TEST_CASE("the map has a legend, a scale and station labels that do not overlap") {
  const Report& r = fullReport();
  SimRobot& robot = r.world->robot();
  const MapPicture pic = mapPicture(robot.map(), &robot.planner(), robot.drives());
  CHECK(pic.svg == r.map);
  CHECK(r.map.find("class='legend'") != std::string::npos);
  CHECK(r.map.find("class='scale'") != std::string::npos);
  for (const char* entry : {">planned path<", ">true trajectory<", ">estimated trajectory (EKF)<", ">obstacle<", ">reflector<", ">station and heading<", ">1 m<"})
    CHECK_MESSAGE(r.map.find(entry) != std::string::npos, std::string(entry));
  int stations = 0;
  for (const auto& s : robot.map().stations()) {
    stations += r.map.find(">" + s.name + "</text>") != std::string::npos;
  }
  CHECK(stations == static_cast<int>(robot.map().stations().size()));
  REQUIRE(pic.texts.size() >= robot.map().stations().size() + 8);
  for (std::size_t i = 0; i < pic.texts.size(); ++i) {
    const TextBox& a = pic.texts[i];
    CHECK_MESSAGE((a.x >= 0 && a.y >= 0 && a.x + a.w <= pic.width && a.y + a.h <= pic.height), a.text);
    for (std::size_t j = i + 1; j < pic.texts.size(); ++j) CHECK_MESSAGE(!overlap(a, pic.texts[j]), a.text, " overlaps ", pic.texts[j].text);
  }
}

TEST_CASE("every arm path lies inside its picture, the centrifuge actions' too") {
  const Report& r = fullReport();
  const auto svgs = svgsWith(r.html, "class='tcp'");
  REQUIRE(svgs.size() >= 20);
  const std::regex viewBox("viewBox='0 0 ([0-9.]+) ([0-9.]+)'"), points("class='tcp'[^>]*points='([^']*)'"), point("(-?[0-9.]+),(-?[0-9.]+)");
  int checked = 0;
  for (const std::string& svg : svgs) {
    std::smatch vb;
    REQUIRE(std::regex_search(svg, vb, viewBox));
    const double w = std::stod(vb[1]), h = std::stod(vb[2]);
    for (auto pl = std::sregex_iterator(svg.begin(), svg.end(), points); pl != std::sregex_iterator(); ++pl) {
      const std::string pts = (*pl)[1];
      for (auto p = std::sregex_iterator(pts.begin(), pts.end(), point); p != std::sregex_iterator(); ++p) {
        const double x = std::stod((*p)[1]), y = std::stod((*p)[2]);
        CHECK((x >= 0 && x <= w && y >= 0 && y <= h));
        ++checked;
      }
    }
  }
  CHECK(checked > 1000);
  CHECK(r.html.find("<h3>LoadAndRunCentrifuge</h3>") != std::string::npos);
}

TEST_CASE("each action shows its own smallest joint-limit margin") {
  const Report& r = fullReport();
  const std::regex margin("<h3>([A-Za-z]+)</h3><p class='margin'>[0-9]+ motions; smallest joint-limit margin ([0-9.]+) deg");
  std::set<std::string> values;
  int actions = 0;
  for (auto m = std::sregex_iterator(r.html.begin(), r.html.end(), margin); m != std::sregex_iterator(); ++m) {
    ++actions;
    values.insert((*m)[2]);
  }
  CHECK(actions >= 20);
  CHECK(values.size() >= 5);  // the run-wide minimum on every action was one value
  // and each is the smallest of that action's planned motions
  for (const auto& a : r.run.actions) {
    double least = 1e9;
    for (const auto& m : r.world->robot().armMotions())
      if (m.start >= a.start && m.start <= a.end && m.planned && !m.atPark) least = std::min(least, m.jointMargin);
    if (least < 1e9)
      CHECK_MESSAGE((r.html.find("<h3>" + a.name + "</h3><p class='margin'>") != std::string::npos &&
                     r.html.find(" motions; smallest joint-limit margin " + formatFixed(least * 57.29577951308232, 1) + " deg") != std::string::npos),
                    a.name);
  }
}

TEST_CASE("each snapshot is captioned with its command and script line, under an overlay of what the engine found") {
  const Report& r = fullReport();
  const auto& snaps = r.world->robot().snapshots();
  REQUIRE(snaps.size() >= 10);
  CHECK(count(r.html, "<figcaption>") == static_cast<int>(snaps.size()));
  const std::regex caption("<figcaption>[0-9.]+ s: <b>(centermodel|confirmmodel|centerregion|selectslot) [a-z]+</b> \\([A-Za-z]+\\.seq:[0-9]+\\)");
  std::set<std::string> commands;
  for (auto m = std::sregex_iterator(r.html.begin(), r.html.end(), caption); m != std::sregex_iterator(); ++m) commands.insert((*m)[1]);
  CHECK(commands == std::set<std::string>{"centermodel", "confirmmodel", "centerregion", "selectslot"});
  // a caption names the command of its kind of look (selectslot starts when centermodel's last look ends)
  const auto kinds = [&](const char* what) {
    return static_cast<int>(std::count_if(snaps.begin(), snaps.end(), [&](const Snapshot& s) { return s.what == what; }));
  };
  CHECK(count(r.html, "<b>selectslot ") == kinds("slot"));
  CHECK(count(r.html, "<b>centerregion ") == kinds("region"));
  CHECK(count(r.html, "<b>centermodel ") + count(r.html, "<b>confirmmodel ") == kinds("model"));
  CHECK(count(r.html, "<figcaption>") == static_cast<int>(std::distance(std::sregex_iterator(r.html.begin(), r.html.end(), caption), std::sregex_iterator())));
  const auto overlays = svgsWith(r.html, "class='snapshot'");
  CHECK(overlays.size() == snaps.size());
  int regions = 0, model = 0, targets = 0;
  for (const auto& o : overlays) {
    regions += o.find("class='region'") != std::string::npos;
    model += o.find("class='model'") != std::string::npos;
    targets += o.find("class='target'") != std::string::npos;
  }
  CHECK(regions == static_cast<int>(snaps.size()));
  CHECK(model >= static_cast<int>(snaps.size()) / 2);
  CHECK(targets >= 5);
}

TEST_CASE("the operator messages of the run are in the report") {
  const Report& r = fullReport();
  REQUIRE(r.world->robot().operatorMessages().size() == 4);
  CHECK(r.html.find("<h2>Operator messages</h2>") != std::string::npos);
  for (const char* text : {"undocked from the charger", "centrifuge started", "CEDEX measurement started", "docked at the charger"})
    CHECK_MESSAGE(r.html.find("</td><td>" + std::string(text) + "</td></tr>") != std::string::npos, text);
}

TEST_CASE("a scanned tube is labelled with what it holds, the supernatant tube only when it holds supernatant") {
  SUBCASE("the full sequence: the scanned tube holds the supernatant") {
    const Report& r = fullReport();
    const std::string tube = r.world->robot().sample().supernatantTube;
    REQUIRE(tube.rfind("BC", 0) == 0);
    CHECK(r.html.find("<th>supernatant tube</th><td>" + tube + "</td>") != std::string::npos);
    CHECK(r.html.find("<th>scanned tube</th><td>" + tube + " (read by scanner after") != std::string::npos);
    CHECK(r.html.find("; holds supernatant)") != std::string::npos);
  }
  SUBCASE("a scanner sequence: an empty barcode tube is scanned") {
    const auto dir = std::filesystem::temp_directory_path() / "labseq_test_report_scan_seq";
    std::filesystem::create_directories(dir);
    std::ofstream(dir / "scan.seq") << "function ScanEmptyTube\n"
                                       "  call UnparkCharger\n"
                                       "  call PickTubeStorageBarcode\n"
                                       "  call HoldTubeScanner\n"
                                       "  call TakeTubeScanner\n"
                                       "end\n";
    const Report r = report("scan", "ScanEmptyTube", {"scripts", "stdlib", dir.string()});
    REQUIRE(r.world->robot().scans().size() == 1);
    const std::string tube = r.world->robot().scans()[0].tube;
    CHECK(r.html.find("<th>supernatant tube</th><td>-</td>") != std::string::npos);
    CHECK(r.html.find("<th>scanned tube</th><td>" + tube + " (read by scanner after") != std::string::npos);
    CHECK(r.html.find("; empty)") != std::string::npos);
  }
}
