// `labseq lint` as a process, the way a technician and a CI job run it: every diagnostic is
// reported unless --max-errors caps them (and then the last line says how many were left out),
// in every format; linting a folder without scripts fails.
#include <doctest/doctest.h>

#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <sys/wait.h>

#include "test/lang/lint_helper.hpp"

using namespace labseq::test;

namespace {

struct Run {
  int status = -1;
  std::string out, err;
};

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// Runs `labseq ARGS` in `dir` (stdout is not a terminal: no colors).
Run runLabseq(const TempDir& dir, const std::string& args) {
  const std::string out = dir.file(".out"), err = dir.file(".err");
  const std::string cmd = "cd '" + dir.path() + "' && '" LABSEQ_BINARY "' " + args + " >'" + out + "' 2>'" + err + "'";
  int rc = std::system(cmd.c_str());
  Run r;
  r.status = WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
  r.out = stripDir(slurp(out), dir.path());
  r.err = slurp(err);
  return r;
}

// 1,121 errors: more than the 1,000 that lint used to print.
std::string manyErrors() {
  std::string s = "function F\n";
  for (int i = 0; i < 1121; ++i) s += "  opne\n";
  return s + "end\n";
}

std::size_t count(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (std::size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

}  // namespace

TEST_CASE("lint reports every error by default, in text, JSON and SARIF") {
  TempDir dir;
  dir.write("scripts/t.seq", manyErrors());
  Run text = runLabseq(dir, "lint");
  CHECK(text.status == 1);
  CHECK(count(text.out, ": error: unknown command 'opne'") == 1121);
  CHECK(text.out.find("not shown") == std::string::npos);
  CHECK(text.err == "1 files, 1 functions: 1121 errors, 0 warnings\n");

  Run json = runLabseq(dir, "lint --format json");
  auto j = nlohmann::json::parse(json.out);
  CHECK(j["diagnostics"].size() == 1121);
  CHECK(j["errors"] == 1121);
  CHECK_FALSE(j.contains("not_shown"));

  Run sarif = runLabseq(dir, "lint --format sarif");
  auto s = nlohmann::json::parse(sarif.out);
  CHECK(s["runs"][0]["results"].size() == 1121);
}

TEST_CASE("--max-errors caps the errors shown and the last line says how many were left out") {
  TempDir dir;
  dir.write("scripts/t.seq", manyErrors());
  Run text = runLabseq(dir, "lint --max-errors 1000");
  CHECK(text.status == 1);
  CHECK(count(text.out, ": error: ") == 1000);
  const std::string last = text.out.substr(text.out.rfind('\n', text.out.size() - 2) + 1);
  CHECK(last == "121 more errors not shown (--max-errors 1000)\n");

  auto j = nlohmann::json::parse(runLabseq(dir, "lint --max-errors 3 --format json").out);
  CHECK(j["diagnostics"].size() == 3);
  CHECK(j["errors"] == 1121);
  CHECK(j["not_shown"] == nlohmann::json{{"errors", 1118}, {"warnings", 0}});

  auto s = nlohmann::json::parse(runLabseq(dir, "lint --max-errors 3 --format sarif").out);
  CHECK(s["runs"][0]["results"].size() == 3);
  CHECK(s["runs"][0]["properties"]["not_shown"]["errors"] == 1118);

  CHECK(runLabseq(dir, "lint --max-errors 0").status != 0);  // a cap of nothing is refused, not "all"
}

TEST_CASE("linting a folder without scripts is an error") {
  TempDir dir;
  Run here = runLabseq(dir, "lint");
  CHECK(here.status == 1);
  CHECK(here.out.empty());
  CHECK(here.err == "labseq lint: error: no .seq files here: there is no scripts/ or stdlib/ folder; run lint where they are or name the files\n");

  dir.write("empty/readme.txt", "not a script\n");
  Run named = runLabseq(dir, "lint empty");
  CHECK(named.status == 1);
  CHECK(named.err == "labseq lint: error: no .seq files in empty\n");

  dir.write("scripts/ok.seq", "function F\n  message \"hi\"\nend\n");
  Run ok = runLabseq(dir, "lint");
  CHECK(ok.status == 0);
  CHECK(ok.err == "1 files, 1 functions: 0 errors, 0 warnings\n");
}

// The state machine is checked beside other errors: a syntax error in one function and a
// precondition that fails in another show in one run.
TEST_CASE("one run shows a syntax error and a state-machine error together") {
  TempDir dir;
  dir.write("scripts/t.seq",
            "attribute lid in {open, closed} = closed\n"
            "function Close\n"
            "  checkstate REQUIRES lid=open CHANGES lid=closed\n"
            "end\n"
            "function Broken\n"
            "  move centrifuge *\n"
            "end\n"
            "function Sequence\n"
            "  call Close\n"
            "end\n");
  Run r = runLabseq(dir, "lint");
  CHECK(r.status == 1);
  CHECK(headerLines(r.out) == std::vector<std::string>{
                                  "scripts/t.seq:6:20: error: syntax error, unexpected end of line, expecting name [E-syntax]",
                                  "scripts/t.seq:9:3: error: unsatisfied precondition at step 1 (call Close): REQUIRES lid=open, but lid is closed here [E-state]",
                                  "scripts/t.seq:1:11: note: lid has its initial value here"});
}

// Either list of a checkstate may be left out; the state checker reads no REQUIRES as no
// requirement and no CHANGES as no change.
TEST_CASE("the state checker with checkstates of one list") {
  TempDir dir;
  dir.write("scripts/t.seq",
            "attribute lid in {open, closed} = closed\n"
            "function OpenLid\n"
            "  checkstate CHANGES lid=open\n"
            "end\n"
            "function NeedsOpen\n"
            "  checkstate REQUIRES lid=open\n"
            "end\n"
            "function Sequence\n"
            "  call NeedsOpen\n"
            "  call OpenLid\n"
            "  call NeedsOpen\n"
            "  call NeedsOpen\n"
            "end\n");
  Run r = runLabseq(dir, "lint --summary");
  CHECK(r.status == 1);
  CHECK(headerLines(r.out) == std::vector<std::string>{
                                  "scripts/t.seq:9:3: error: unsatisfied precondition at step 1 (call NeedsOpen): REQUIRES lid=open, but lid is closed here [E-state]",
                                  "scripts/t.seq:1:11: note: lid has its initial value here"});
  dir.write("scripts/t.seq", "attribute lid in {open, closed} = closed\n"
                             "function OpenLid\n  checkstate CHANGES lid=open\nend\n"
                             "function NeedsOpen\n  checkstate REQUIRES lid=open\nend\n"
                             "function Sequence\n  call OpenLid\n  call NeedsOpen\n  call NeedsOpen\nend\n");
  Run ok = runLabseq(dir, "lint --summary");
  CHECK(ok.status == 0);
  CHECK(ok.out == "OpenLid: REQUIRES -  CHANGES lid=open  [declared]\n"
                  "NeedsOpen: REQUIRES lid=open  CHANGES -  [declared]\n"
                  "Sequence: REQUIRES -  CHANGES lid=open  [computed]\n");
}
