// `labseq lsp` as an editor sees it, over pipes to the child process:
//   1. a database of 500 generated files (200,000 lines, 2,000 functions); a one-character edit
//      through didChange, timed until the publishDiagnostics for that document arrives (the whole
//      database re-checked incrementally): median and p99, goal < 5 ms;
//   2. completion requests answered: the commands at a statement's start, and the 2,000 functions
//      after `call `: median and p99, goal < 2 ms.
// Beside each figure, the server's own CPU time per edit or request (its mean, from /proc: the
// machine may be shared, and then the wall times say more about the other programs).
// bench_lsp [EDITS]: the number of timed edits and requests (default 300).
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iterator>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "test/cli/lsp_client.hpp"

using namespace labseq::test;
using Clock = std::chrono::steady_clock;

namespace {

const char* kDecls = R"(attribute holding in {false, charger, sampler, pipette, scanner} = charger
attribute gripper in {empty, nunc, cedex} = empty
color blue angle 215deg
trsf lidgrip = 0 0 120mm 0 180deg 0
trsf disp = 0 0 0 0 0 0
trsf approach = 0 0 -50mm 0 0 0
device centrifuge
  station 4.20m 1.35m 90deg
  base 600mm 0 400mm 0 0 90deg
  frame lid 0 0 100mm 0 0 0
end
function Leaf(at: device, depth: length)
  move at * approach
  fmove [ABORT, fz=15N] at * lidgrip
end
)";

const char* kBody[] = {
    "  move centrifuge * disp * lidgrip", "  movej centrifuge.lid * inv(lidgrip)", "  call Leaf centrifuge 35mm",
    "  open",                             "  settrsf disp 0 0 5mm 0 0 10deg",      "  close   # grip the tube",
    "  mobile move centrifuge",           "  callif TRANS disp < 5mm Leaf centrifuge 2mm", "  wait 2s",
    "  centerregion blue disp centrifuge * approach",
};

// 500 files of 4 functions of 100 lines.
void generate(const std::string& dir) {
  std::filesystem::create_directories(dir);
  std::ofstream(dir + "/decl.seq") << kDecls;
  for (int f = 0; f < 500; ++f) {
    std::ofstream out(dir + "/actions" + std::to_string(f) + ".seq");
    for (int k = 0; k < 4; ++k) {
      int fn = f * 4 + k;
      out << "function Action" << fn << "\n  checkstate REQUIRES holding=false CHANGES gripper=empty\n";
      for (int i = 0; i < 97; ++i) out << kBody[(fn + i) % 10] << "\n";
      out << "end\n";
    }
  }
}

double ms(Clock::duration d) { return std::chrono::duration<double, std::milli>(d).count(); }

// User and system CPU time of a process so far (clock ticks of 10 ms: meaningful over many edits).
double cpuMsOf(pid_t pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/stat");
  std::string stat((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::istringstream fields(stat.substr(stat.rfind(')') + 2));  // after the command's name
  std::string field;
  double ticks = 0;
  for (int i = 3; i <= 15 && fields >> field; ++i)
    if (i >= 14) ticks += std::atof(field.c_str());  // utime, stime
  return ticks * 1e3 / static_cast<double>(::sysconf(_SC_CLK_TCK));
}

void serverCpu(double fromMs, double toMs, std::size_t count) {
  std::printf("%-58s server cpu mean %6.3f ms\n", "", (toMs - fromMs) / static_cast<double>(count));
}

void report(const char* what, std::vector<double> v, double goal) {
  std::sort(v.begin(), v.end());
  double median = v[v.size() / 2], p99 = v[std::min(v.size() - 1, v.size() * 99 / 100)];
  std::printf("%-58s median %6.3f ms  p99 %6.3f ms  (goal < %.0f ms: %s)\n", what, median, p99, goal, p99 < goal ? "met" : median < goal ? "median met" : "missed");
}

// The 0-based line of the first line equal to `text`.
int lineOf(const std::string& file, const std::string& text) {
  std::ifstream in(file);
  std::string line;
  for (int n = 0; std::getline(in, line); ++n)
    if (line == text) return n;
  return -1;
}

}  // namespace

int main(int argc, char** argv) {
  const int runs = argc > 1 ? std::max(10, std::atoi(argv[1])) : 300;
  char tmpl[] = "/tmp/labseq_bench_lsp_XXXXXX";
  std::string dir = ::mkdtemp(tmpl);
  generate(dir);
  std::string path = std::filesystem::canonical(dir + "/actions250.seq").string(), uri = fileUri(path);
  std::stringstream text;
  text << std::ifstream(path).rdbuf();
  int openLine = lineOf(path, "  open"), callLine = lineOf(path, "  call Leaf centrifuge 35mm");

  LspClient lsp({LABSEQ_BINARY, "lsp", "--db", dir});
  auto t0 = Clock::now();
  json init = lsp.call("initialize", {{"capabilities", json::object()}});
  if (!init.contains("result")) return std::fprintf(stderr, "initialize failed: %s\n", init.dump().c_str()), 1;
  std::printf("labseq lsp: 501 files, 200,015 lines; initialize (first check) %.1f ms\n", ms(Clock::now() - t0));
  lsp.notify("initialized", json::object());
  lsp.notify("textDocument/didOpen", {{"textDocument", {{"uri", uri}, {"languageId", "seq"}, {"version", 1}, {"text", text.str()}}}});
  json first = lsp.diagnosticsFor(uri);
  if (first.is_null() || !first["diagnostics"].empty()) return std::fprintf(stderr, "the generated database is not clean\n"), 1;

  // 1. `open` <-> `opan`: an unknown command appears and goes, one character each time.
  std::vector<double> edits, breaking, fixing;
  double cpuFrom = 0;
  for (int i = 0; i < runs + 10; ++i) {
    if (i == 10) cpuFrom = cpuMsOf(lsp.pid());
    bool broken = i % 2 == 0;
    json change = {{"range", {{"start", {{"line", openLine}, {"character", 4}}}, {"end", {{"line", openLine}, {"character", 5}}}}}, {"text", broken ? "a" : "e"}};
    auto start = Clock::now();
    lsp.notify("textDocument/didChange", {{"textDocument", {{"uri", uri}, {"version", i + 2}}}, {"contentChanges", {change}}});
    json d = lsp.diagnosticsFor(uri);
    auto took = Clock::now() - start;
    if (d.is_null() || d["diagnostics"].size() != (broken ? 1u : 0u)) return std::fprintf(stderr, "edit %d: wrong diagnostics %s\n", i, d.dump().c_str()), 1;
    if (i >= 10) edits.push_back(ms(took)), (broken ? breaking : fixing).push_back(ms(took));
  }
  report("diagnostics after a one-character edit (500 files)", edits, 5);
  serverCpu(cpuFrom, cpuMsOf(lsp.pid()), edits.size());
  report("  of which the edits that break the file (open -> opan)", breaking, 5);
  report("  of which the edits that fix it (opan -> open)", fixing, 5);

  // 2. Completion.
  auto timeCompletion = [&](const char* what, int line, int character, std::size_t atLeast) {
    std::vector<double> v;
    double from = 0;
    for (int i = 0; i < runs + 10; ++i) {
      if (i == 10) from = cpuMsOf(lsp.pid());
      auto start = Clock::now();
      json r = lsp.call("textDocument/completion", {{"textDocument", {{"uri", uri}}}, {"position", {{"line", line}, {"character", character}}}});
      auto took = Clock::now() - start;
      if (!r.contains("result") || r["result"]["items"].size() < atLeast) return std::fprintf(stderr, "%s: %s\n", what, r.dump().substr(0, 200).c_str()), false;
      if (i >= 10) v.push_back(ms(took));
    }
    report(what, v, 2);
    serverCpu(from, cpuMsOf(lsp.pid()), v.size());
    return true;
  };
  if (!timeCompletion("completion: commands at a statement's start", openLine, 2, 20)) return 1;
  // After `call `: 2,001 functions, cut to the first 200 (isIncomplete: the editor asks again as the
  // name is typed); after `call Action19`: the 111 functions whose names start so.
  if (!timeCompletion("completion: `call ` (2,001 functions, 200 sent)", callLine, 7, 200)) return 1;
  lsp.notify("textDocument/didChange", {{"textDocument", {{"uri", uri}, {"version", runs + 100}}},
                                        {"contentChanges", {{{"range", {{"start", {{"line", callLine}, {"character", 7}}}, {"end", {{"line", callLine}, {"character", 11}}}}}, {"text", "Action19"}}}}});
  lsp.diagnosticsFor(uri);
  if (!timeCompletion("completion: `call Action19` (111 functions)", callLine, 15, 111)) return 1;

  lsp.call("shutdown", nullptr);
  lsp.notify("exit", nullptr);
  lsp.wait();
  std::filesystem::remove_all(dir);
  return 0;
}
