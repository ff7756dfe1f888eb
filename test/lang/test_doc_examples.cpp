// docs/diagnostics.md shows, for each code, a wrong script and "the exact output of labseq lint"
// for it. This test lints every such script (a code block followed by an output block in the same
// section) as `labseq lint FILE` does, with the state-machine checker, and compares the output
// byte for byte, so that the page stays true and every code has a test with its exact text.
#include <fstream>
#include <map>
#include <regex>
#include <set>

#include "lang/statecheck.hpp"
#include "test/lang/lint_helper.hpp"

using namespace labseq::test;

namespace {

struct Block {
  std::string section;  // the "### " heading it is under
  std::string text;
  int line = 0;  // of its opening fence, 1-based
};

std::vector<Block> fencedBlocks(const std::string& path) {
  std::ifstream in(path);
  REQUIRE(in.good());
  std::vector<Block> blocks;
  std::string line, section;
  int number = 0;
  while (std::getline(in, line)) {
    ++number;
    if (line.rfind("### ", 0) == 0) section = line;
    if (line.rfind("```", 0) != 0) continue;
    Block b{section, "", number};
    while (std::getline(in, line) && line.rfind("```", 0) != 0) {
      ++number;
      b.text += line + "\n";
    }
    ++number;
    blocks.push_back(std::move(b));
  }
  return blocks;
}

// The file an output block is about, if it is one: "NAME.seq:LINE:COL: ...".
std::string outputFile(const std::string& text) {
  static const std::regex header(R"(^([\w.-]+\.seq):\d+:\d+: )");
  std::smatch m;
  return std::regex_search(text, m, header) ? m[1].str() : "";
}

// `labseq lint FILE`: the file alone, names, arguments, structure and the state machine.
std::string lintAsTheTool(const std::string& name, const std::string& script) {
  TempDir dir;
  dir.write(name, script);
  labseq::Database db({dir.file(name)}, standardTable());
  db.setAnalysis(labseq::lang::checkStateMachine);
  db.refresh();
  return stripDir(formatDiags(db), dir.path());
}

std::set<std::string> codesIn(const std::string& text) {
  static const std::regex code(R"(\[([EW]-[a-z0-9-]+)\]$)");
  std::set<std::string> codes;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) {
    std::smatch m;
    if (std::regex_search(line, m, code)) codes.insert(m[1].str());
  }
  return codes;
}

}  // namespace

TEST_CASE("every example of docs/diagnostics.md gives exactly the output shown") {
  const auto blocks = fencedBlocks(std::string(LABSEQ_SOURCE_DIR) + "/docs/diagnostics.md");
  std::set<std::string> covered;
  int checked = 0;
  for (std::size_t i = 1; i < blocks.size(); ++i) {
    const std::string file = outputFile(blocks[i].text);
    const Block& script = blocks[i - 1];
    // An output block right after a script of the same section; other outputs ("more cases") show no script.
    if (file.empty() || !outputFile(script.text).empty() || script.section != blocks[i].section) continue;
    CAPTURE(blocks[i].section);
    CAPTURE(blocks[i].line);
    CHECK(lintAsTheTool(file, script.text) == blocks[i].text);
    auto codes = codesIn(blocks[i].text);
    covered.insert(codes.begin(), codes.end());
    ++checked;
  }
  CHECK(checked >= 30);
  // The codes whose exact text no other test pins are all among them.
  for (const char* code : {"E-number", "E-state", "W-state", "W-reasonability", "W-unguarded"}) {
    CAPTURE(code);
    CHECK(covered.count(code) == 1);
  }
}

TEST_CASE("the E-limit example: a function with 65 newtrsf lines") {
  // The page describes this script instead of showing its 67 lines.
  std::string script = "function ManyTransforms\n";
  for (int i = 0; i <= 64; ++i) script += "  newtrsf t" + std::to_string(i) + " 0 0 0 0 0 0\n";
  script += "end\n";
  const auto blocks = fencedBlocks(std::string(LABSEQ_SOURCE_DIR) + "/docs/diagnostics.md");
  std::string shown;
  for (const auto& b : blocks)
    if (outputFile(b.text) == "E-limit.seq") shown = b.text;
  REQUIRE_FALSE(shown.empty());
  CHECK(lintAsTheTool("E-limit.seq", script) == shown);
}
