// The formatter (lang/format.hpp): the canonical layout line by line, idempotence, comments and
// continuations kept, messy text (tabs, CRLF, trailing blanks), and that it never changes what a
// script means: every shipped script and a messy copy of each compile to the same program.
#include "lang/format.hpp"

#include <doctest/doctest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "lang/layout.hpp"
#include "lint_helper.hpp"

using namespace labseq;
namespace fs = std::filesystem;

namespace {

std::string fmt(const std::string& text) {
  Result<std::string> r = lang::formatSource(text);
  INFO("input:\n" << text);
  REQUIRE_MESSAGE(r.ok(), (r.ok() ? std::string() : r.error().message));
  return *r;
}

std::string readAll(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// Every shipped script, relative path and text.
std::vector<std::pair<std::string, std::string>> shippedScripts() {
  std::vector<std::pair<std::string, std::string>> out;
  const fs::path root = LABSEQ_SOURCE_DIR;
  for (const char* dir : {"scripts", "stdlib"})
    for (auto& e : fs::recursive_directory_iterator(root / dir))
      if (e.path().extension() == ".seq") out.emplace_back(fs::relative(e.path(), root).string(), readAll(e.path()));
  std::sort(out.begin(), out.end());
  return out;
}

// The same tokens on the same lines, laid out badly: tabs and runs of blanks between tokens and
// around punctuation, tab indentation, trailing blanks, CRLF, blank lines at the end. Strings and
// comments are left as they are.
std::string messUp(const std::string& text) {
  std::string out;
  bool inString = false, inComment = false, lineStart = true;
  auto isIdent = [](char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_'; };
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (c == '\n') {
      out += " \t ";  // trailing blanks
      out += "\r\n";
      inString = inComment = false;
      lineStart = true;
      continue;
    }
    if (lineStart && c == ' ') {
      out += '\t';  // a tab for each indentation space
      continue;
    }
    lineStart = false;
    if (inComment || (inString && c != '"')) {
      out += c;
      continue;
    }
    if (c == '"') inString = !inString;
    if (c == '#') inComment = true;
    const bool dot = c == '.' && i > 0 && isIdent(text[i - 1]) && !std::isdigit(static_cast<unsigned char>(text[i - 1])) && i + 1 < text.size() && std::isalpha(static_cast<unsigned char>(text[i + 1]));
    if (c == ' ') out += " \t";
    else if (std::strchr("=,*()[]{}:", c) != nullptr || dot) out += std::string(" ") + c + "\t";
    else out += c;
  }
  return out + "\r\n \r\n\t\r\n";
}

// What a program means, as text: every function's code, operands and constants with their lines
// (not columns, which the layout changes), the declarations, and the device properties as words
// (the engines read them as words; the formatter puts one space between them).
std::string meaning(const vm::Program& p, bool withLines) {
  std::ostringstream s;
  s.precision(17);
  for (const auto& a : p.attributes) {
    s << "attribute " << a.name << ' ' << a.initial << ' ' << a.reasonability;
    for (auto& v : a.values) s << ' ' << v;
    s << '\n';
  }
  for (const auto& c : p.colors) s << "color " << c.name << ' ' << c.angle << '\n';
  auto matrix = [&](const Eigen::Isometry3d& m) {
    for (int i = 0; i < 16; ++i) s << ' ' << m.matrix().data()[i];
  };
  for (const auto& d : p.devices) {
    s << "device " << d.name << ' ' << d.hasStation << ' ' << d.station[0] << ' ' << d.station[1] << ' ' << d.station[2];
    matrix(d.frame);
    for (const auto& f : d.frames) {
      s << " frame " << f.name;
      matrix(f.pose);
    }
    for (const auto& [key, value] : d.properties) {
      std::istringstream words(value);
      s << " property " << key << ':';
      for (std::string w; words >> w;) s << ' ' << w;
    }
    s << '\n';
  }
  for (std::size_t g = 0; g < p.globalTrsfNames.size(); ++g) {
    s << "trsf " << p.globalTrsfNames[g];
    matrix(p.globalTrsfInit[g]);
    s << '\n';
  }
  for (const auto& f : p.functions) {
    s << "function " << f->name << ' ' << fs::path(f->file).filename().string() << ' ' << (withLines ? f->line : 0) << '\n';
    for (auto& prm : f->params) s << "  param " << prm.name << ' ' << static_cast<int>(prm.kind) << '\n';
    for (std::size_t i = 0; i < f->code.size(); ++i) {
      const vm::Instr& in = f->code[i];
      s << "  " << vm::opName(in.op) << ' ' << int(in.a) << ' ' << in.b << ' ' << in.c << " line " << (withLines ? f->lines[i] : 0) << '\n';
    }
    for (auto& o : f->operands) s << "  operand " << int(o.source) << ' ' << int(o.kind) << ' ' << int(o.extra) << ' ' << o.index << '\n';
    for (double n : f->numbers) s << "  number " << n << '\n';
    for (auto& t : f->trsfConsts) {
      s << "  trsfconst";
      matrix(t);
      s << '\n';
    }
    for (auto& str : f->strings) s << "  string " << str << '\n';
    for (auto& pf : f->poseFactors) s << "  factor " << int(pf.kind) << ' ' << int(pf.source) << ' ' << pf.inverse << ' ' << pf.index << ' ' << pf.frame << '\n';
    for (auto& pq : f->poseqs) s << "  poseq " << pq.first << ' ' << pq.count << '\n';
    for (auto& fsp : f->forceSpecs) {
      s << "  force " << int(fsp.ctrlMask) << ' ' << int(fsp.abortMask) << ' ' << fsp.forceNormLimit << ' ' << fsp.torqueNormLimit;
      for (int i = 0; i < 6; ++i) s << ' ' << fsp.setpoint[i] << ' ' << fsp.limit[i];
      s << '\n';
    }
    for (auto& n : f->localTrsfNames) s << "  local " << n << '\n';
    for (auto c : f->callees) s << "  callee " << c << '\n';
    s << "  rule " << f->hasRule;
    for (auto [a, v] : f->rule.requires_) s << " R" << a << '=' << v;
    for (auto [a, v] : f->rule.changes) s << " C" << a << '=' << v;
    s << '\n';
  }
  return s.str();
}

// Compiles the files as one script database; fails the test if it does not compile.
std::string compiledMeaning(const std::vector<std::pair<std::string, std::string>>& files, bool withLines = true) {
  test::TempDir dir;
  for (const auto& [name, text] : files) dir.write(name, text);
  Database db({dir.path()}, test::standardTable());
  INFO(test::formatDiags(db));
  REQUIRE(db.refresh());
  REQUIRE(db.program() != nullptr);
  return meaning(*db.program(), withLines);
}

}  // namespace

TEST_CASE("fmt: indentation, spacing and continuations have one layout") {
  const std::string messy =
      "attribute  gripper in{ empty ,nunc , cedex }=empty\n"
      "trsf   lidgrip=0 0\t120mm 0 180deg 0\n"
      "device centrifuge\n"
      "station 4.20m 1.35m 90deg\n"
      "\t\t  frame lid 0 0 100mm 0 0 0\n"
      "end\n"
      "function  Hold ( at : device , depth:length )\n"
      "checkstate   REQUIRES gripper = nunc ,\\\n"
      "          CHANGES gripper= empty\n"
      "        fmove [ CTRL , fz = -5N ] [ABORT, f=30N]  at . lid *inv( lidgrip )\n"
      "callif TRANS lidgrip<=5mm Leaf at depth\n"
      "message \"two  spaces\tkept\"\n"
      "  end\n"
      "function Leaf(at: device, depth: length)\n"
      "  open\n"
      "end\n";
  const std::string canonical =
      "attribute gripper in {empty, nunc, cedex} = empty\n"
      "trsf lidgrip = 0 0 120mm 0 180deg 0\n"
      "device centrifuge\n"
      "  station 4.20m 1.35m 90deg\n"
      "  frame lid 0 0 100mm 0 0 0\n"
      "end\n"
      "function Hold(at: device, depth: length)\n"
      "  checkstate REQUIRES gripper=nunc, \\\n"
      "      CHANGES gripper=empty\n"
      "  fmove [CTRL,fz=-5N] [ABORT,f=30N] at.lid * inv(lidgrip)\n"
      "  callif TRANS lidgrip <= 5mm Leaf at depth\n"
      "  message \"two  spaces\tkept\"\n"
      "end\n"
      "function Leaf(at: device, depth: length)\n"
      "  open\n"
      "end\n";
  CHECK(fmt(messy) == canonical);
  CHECK(fmt(canonical) == canonical);
  // The continuation moved no line: the program is the same, lines included.
  CHECK(compiledMeaning({{"t.seq", messy}}) == compiledMeaning({{"t.seq", canonical}}));
}

TEST_CASE("fmt: comments are kept, and trailing comments of consecutive lines share a column") {
  const std::string text =
      "# header comment  \n"
      "function F   # the function\n"
      "    # inside, indented with the block\n"
      "  open # first\n"
      "  pushspeed 0.25    # second, a longer line above it\n"
      "  popspeed\n"
      "\tclose  #  alone: two spaces  \n"
      "#\tat the left edge\n"
      "end\n";
  const std::string expected =
      "# header comment\n"
      "function F  # the function\n"
      "  # inside, indented with the block\n"
      "  open            # first\n"
      "  pushspeed 0.25  # second, a longer line above it\n"
      "  popspeed\n"
      "  close  #  alone: two spaces\n"
      "  #\tat the left edge\n"
      "end\n";
  CHECK(fmt(text) == expected);
  CHECK(fmt(expected) == expected);
}

TEST_CASE("fmt: the examples of docs/fmt.md") {
  CHECK(fmt("device centrifuge\n"
            "  frame lid 100mm 0 -20mm 0 0 0          # lid handle, lid closed\n"
            "  frame grip 0 0 40mm 0 0 0              # a tube in the cage\n"
            "  frame button -60mm 50mm -10mm 0 0 0    # start/stop button surface\n"
            "  clearance 2mm\n"
            "  runtime 150s  # the run\n"
            "end\n") ==
        "device centrifuge\n"
        "  frame lid 100mm 0 -20mm 0 0 0        # lid handle, lid closed\n"
        "  frame grip 0 0 40mm 0 0 0            # a tube in the cage\n"
        "  frame button -60mm 50mm -10mm 0 0 0  # start/stop button surface\n"
        "  clearance 2mm\n"
        "  runtime 150s  # the run\n"
        "end\n");
  const std::string continued = "function F\n  checkstate REQUIRES holding=false, gripper=nunc \\\n      CHANGES gripper=empty\nend\n";
  CHECK(fmt("function F\ncheckstate REQUIRES holding=false,gripper=nunc\\\nCHANGES gripper=empty\nend\n") == continued);
  CHECK(fmt("attribute a in {x,y} = x\nfunction GoTo (dev : device,d: trsf)\n"
            "  fmove [ABORT, fz=8N, f=10N] dev . lid * inv (d)\nend\n") ==
        "attribute a in {x, y} = x\nfunction GoTo(dev: device, d: trsf)\n  fmove [ABORT,fz=8N,f=10N] dev.lid * inv(d)\nend\n");
}

TEST_CASE("fmt: a comment's backslash is not a continuation, a real continuation is kept") {
  const std::string text =
      "function F\n"
      "  open   # not continued \\\n"
      "  move  inv(a) *\\\n"
      "b   \\   \n"
      "\n"
      "  close\n"
      "end\n";
  const std::string expected =
      "function F\n"
      "  open  # not continued \\\n"
      "  move inv(a) * \\\n"
      "      b \\\n"
      "\n"
      "  close\n"
      "end\n";
  CHECK(fmt(text) == expected);
  CHECK(fmt(expected) == expected);
}

TEST_CASE("fmt: CRLF, tabs, trailing blanks, blank lines at the end and a missing last newline") {
  CHECK(fmt("function F\r\n\topen \t\r\n\r\n \t\r\n  close\r\nend \r\n\r\n\r\n \t\n") == "function F\n  open\n\n\n  close\nend\n");
  CHECK(fmt("trsf a = 0 0 0 0 0 0") == "trsf a = 0 0 0 0 0 0\n");
  CHECK(fmt("\n\n# line 3\n") == "\n\n# line 3\n");  // leading blank lines keep the line numbers
  CHECK(fmt("") == "");
  CHECK(fmt("  \n\t\n") == "");
}

TEST_CASE("fmt: a file that does not parse is refused with its first error's line and column") {
  Result<std::string> r = lang::formatSource("function F\n  open\n  move a *\n  close )\nend\n");
  REQUIRE_FALSE(r.ok());
  CHECK(r.error().code == ErrorCode::Invalid);
  CHECK(r.error().message ==
        "3:11: error: syntax error, unexpected end of line, expecting name [E-syntax] (and 1 more; labseq lint shows them all)");
  Result<std::string> unterminated = lang::formatSource("function F\n  message \"no end\nend\n");
  REQUIRE_FALSE(unterminated.ok());
  CHECK(unterminated.error().message == "2:11: error: unterminated string: a string ends on its own line with \" [E-string]");
}

TEST_CASE("fmt: the layout scan keeps tokens, comments and continuations of each line") {
  lang::LayoutText layout;
  lang::scanLayout("move a.b * inv(c) \\\r\n  1.5e3mm -.5 <= \"x \\\" y\" # note \t\r\n", layout);
  REQUIRE(layout.lines.size() == 2);
  CHECK(layout.lines[0].continued);
  CHECK(layout.lines[0].tokenCount == 9);
  CHECK(layout.lines[1].comment == "# note");
  std::vector<std::string> second;
  for (uint32_t k = 0; k < layout.lines[1].tokenCount; ++k) second.emplace_back(layout.tokens[layout.lines[1].firstToken + k].text);
  CHECK(second == std::vector<std::string>{"1.5e3mm", "-.5", "<=", "\"x \\\" y\""});
  CHECK(layout.tokens[layout.lines[1].firstToken].kind == lang::LayoutToken::Kind::Number);
}

TEST_CASE("fmt: every shipped script is formatted idempotently and compiles to the same program") {
  const auto files = shippedScripts();
  REQUIRE(files.size() >= 20);
  std::vector<std::pair<std::string, std::string>> formatted, messy;
  for (const auto& [name, text] : files) {
    INFO(name);
    const std::string once = fmt(text);
    CHECK(fmt(once) == once);
    const std::string mess = messUp(text);
    CHECK(mess != text);
    CHECK(fmt(mess) == once);  // the messy copy has the same one layout
    // Nothing of the text is lost: the same comments on the same lines.
    lang::LayoutText before, after;
    lang::scanLayout(text, before);
    lang::scanLayout(once, after);
    for (std::size_t i = 0; i < before.lines.size(); ++i)
      CHECK(before.lines[i].comment == (i < after.lines.size() ? after.lines[i].comment : std::string_view()));
    formatted.emplace_back(name, once);
    messy.emplace_back(name, mess);
  }
  const std::string original = compiledMeaning(files);
  CHECK(original.find("function SampleManagement") != std::string::npos);
  CHECK(compiledMeaning(formatted) == original);
  CHECK(compiledMeaning(messy) == original);
}
