#pragma once
// Test helpers: write .seq files into a fresh temporary directory, run the script database over
// it with the standard builtins (no robot), and return the diagnostics in their text form with the
// directory stripped, one header line ("t.seq:3:5: error: message [E-code]") per diagnostic or note.
#include <doctest/doctest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "builtins/standard.hpp"
#include "lang/diagnostics.hpp"
#include "runtime/database.hpp"

namespace labseq::test {

// Declarations most cases need; always clean on its own.
inline const char* kDecls = R"(attribute holding in {false, charger, sampler, pipette, scanner} = charger
attribute gripper in {empty, nunc, cedex} = empty
attribute tubeempty in {true, false} = true  reasonability
color blue angle 215deg
trsf lidgrip = 0 0 120mm 0 180deg 0
trsf disp = 0 0 0 0 0 0
device centrifuge
  station 4.20m 1.35m 90deg
  base 1m 0 500mm 0 0 90deg
  frame lid 0 0 100mm 0 0 0
end
device scanner
  station 1m 2m 0deg
end
)";

class TempDir {
 public:
  TempDir() {
    char tmpl[] = "/tmp/labseq_test_XXXXXX";
    const char* d = ::mkdtemp(tmpl);
    REQUIRE(d != nullptr);
    path_ = d;
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const std::string& path() const { return path_; }
  std::string file(const std::string& name) const { return path_ + "/" + name; }
  void write(const std::string& name, const std::string& text) const {
    std::filesystem::create_directories(std::filesystem::path(file(name)).parent_path());
    std::ofstream out(file(name), std::ios::binary | std::ios::trunc);
    out << text;
    REQUIRE(out.good());
  }

 private:
  std::string path_;
};

inline const vm::BuiltinTable& standardTable() {
  static const vm::BuiltinTable table = [] {
    vm::BuiltinTable t;
    builtins::registerStandard(t, nullptr);
    return t;
  }();
  return table;
}

inline std::string formatDiags(const Database& db, lang::DiagnosticFormat format = lang::DiagnosticFormat::Text) {
  std::ostringstream out;
  lang::printDiagnostics(out, db.sources(), db.diagnostics(), format, false);
  return out.str();
}

inline std::string stripDir(std::string s, const std::string& dir) {
  std::string prefix = dir + "/";
  for (std::size_t at; (at = s.find(prefix)) != std::string::npos;) s.erase(at, prefix.size());
  return s;
}

// Header lines of the text output (source lines and carets start with two spaces).
inline std::vector<std::string> headerLines(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);)
    if (line.rfind("  ", 0) != 0) out.push_back(line);
  return out;
}

struct LintResult {
  bool ok = false;
  std::vector<std::string> lines;  // header lines, directory stripped
  std::string text;                // full text output, directory stripped
  std::size_t errors = 0, warnings = 0;
};

inline LintResult lintFiles(const std::vector<std::pair<std::string, std::string>>& files) {
  TempDir dir;
  for (const auto& [name, text] : files) dir.write(name, text);
  Database db({dir.path()}, standardTable());
  LintResult r;
  r.ok = db.refresh();
  r.text = stripDir(formatDiags(db), dir.path());
  r.lines = headerLines(r.text);
  r.errors = db.diagnostics().errorCount();
  r.warnings = db.diagnostics().warningCount();
  return r;
}

// One file t.seq, next to decl.seq holding kDecls.
inline LintResult lint(const std::string& text) { return lintFiles({{"decl.seq", kDecls}, {"t.seq", text}}); }
// A function F with the given body lines in t.seq.
inline LintResult lintBody(const std::string& body) { return lint("function F\n" + body + "end\n"); }

inline LintResult fromLines(std::vector<std::string> lines) {
  LintResult r;
  r.lines = std::move(lines);
  return r;
}

inline std::string joined(const std::vector<std::string>& v) {
  std::string s;
  for (auto& x : v) s += x + "\n";
  return s;
}

}  // namespace labseq::test

// Compares the diagnostics' header lines with the expected ones, showing both in full on failure.
#define CHECK_DIAGS(result, ...)                                                   \
  do {                                                                             \
    const std::vector<std::string> expected_ = __VA_ARGS__;                         \
    const auto& r_ = (result);                                                     \
    INFO("actual:\n" << ::labseq::test::joined(r_.lines));                         \
    CHECK(::labseq::test::joined(r_.lines) == ::labseq::test::joined(expected_));  \
  } while (0)
