// Bad input of every sort ends in diagnostics, never a crash, an exception or unbounded output.
#include <unistd.h>

#include <filesystem>

#include "lang/lexer.hpp"
#include "lang/parse.hpp"
#include "test/fuzz/lexer_compat.hpp"
#include "test/lang/lint_helper.hpp"

using namespace labseq::test;

namespace {
bool hasCode(const LintResult& r, const std::string& code) { return r.text.find("[" + code + "]") != std::string::npos; }
}  // namespace

TEST_CASE("10000 levels of inv(") {
  std::string s = "function F\n  move ";
  for (int i = 0; i < 10000; ++i) s += "inv(";
  s += "lidgrip";
  for (int i = 0; i < 10000; ++i) s += ")";
  s += "\n  opne\nend\n";
  LintResult r;
  REQUIRE_NOTHROW(r = lint(s));
  CHECK_FALSE(r.ok);
  CHECK(hasCode(r, "E-nesting"));
}

// E-nesting is reported once a line, so the real error on the next line still shows.
TEST_CASE("too deep nesting is reported once per line and later errors still show") {
  std::string s = "  move ";
  for (int i = 0; i < 10000; ++i) s += "inv(";
  s += "lidgrip";
  for (int i = 0; i < 10000; ++i) s += ")";
  auto r = lintBody(s + "\n  opne\n");
  CHECK_DIAGS(r, {"t.seq:2:139: error: nesting deeper than 32 levels [E-nesting]",
                  "t.seq:3:3: error: unknown command 'opne' (did you mean 'open'?) [E-unknown-command]"});
  CHECK(r.errors == 2);
}

TEST_CASE("10000 unclosed brackets and parentheses") {
  std::string s = "function F\n  fmove ";
  for (int i = 0; i < 10000; ++i) s += i % 2 ? "(" : "[";
  s += "\nend\n";
  LintResult r;
  REQUIRE_NOTHROW(r = lint(s));
  CHECK_FALSE(r.ok);
  CHECK(hasCode(r, "E-nesting"));
}

TEST_CASE("a 1 MB line") {
  std::string s = "function F\n  move lidgrip";
  while (s.size() < (1u << 20)) s += " * lidgrip";
  s += "\nend\n";
  LintResult r;
  REQUIRE_NOTHROW(r = lint(s));
  CHECK(r.ok);
  // A 1 MB line with an error: the echoed source line is cut around the caret.
  std::string bad = "function F\n  move lidgrip";
  while (bad.size() < (1u << 20)) bad += " * lidgrip";
  bad += " * nothing\nend\n";
  REQUIRE_NOTHROW(r = lint(bad));
  CHECK_FALSE(r.ok);
  CHECK(hasCode(r, "E-unknown-name"));
  CHECK(r.text.size() < 2000);
}

TEST_CASE("a 1 MB name, a 1 MB number and a 1 MB string") {
  std::string name(1u << 20, 'a');
  std::string num(1u << 20, '1');
  std::string str(1u << 20, 'x');
  LintResult r;
  REQUIRE_NOTHROW(r = lintBody("  " + name + "\n  mobile forward " + num + "mm\n  message \"" + str + "\"\n  move " + name + "\n"));
  CHECK_FALSE(r.ok);
  CHECK(hasCode(r, "E-unknown-command"));
}

// Messages quote at most a bounded part of a huge token.
TEST_CASE("messages quote at most a bounded part of a huge token") {
  std::string name(1u << 20, 'a');
  std::string num(1u << 20, '1');
  auto r = lintBody("  " + name + "\n  mobile forward " + num + "mm\n  move " + name + "\n");
  CHECK(r.errors >= 3);
  CHECK(r.text.size() < 20000);
}

TEST_CASE("invalid UTF-8 outside and inside strings and comments") {
  auto r = lintBody("  open \xc3\x28\n  message \"\xff\xfe\"\n  # comment \xff is fine\n  message \"caf\xc3\xa9\"\n");
  CHECK_DIAGS(r, {"t.seq:2:8: error: non-ASCII byte \\xc3 outside a string or comment [E-utf8]",
               "t.seq:2:9: error: syntax error, unexpected ( [E-syntax]",
               "t.seq:3:11: error: string is not valid UTF-8 text [E-utf8]"});
}

TEST_CASE("UTF-8 that only looks well formed is refused in a string") {
  // An overlong slash, a UTF-16 surrogate, a code point above U+10FFFF, a lead byte no UTF-8
  // uses, and a bad byte after a tab: each would make the JSON and SARIF outputs invalid text.
  for (std::string bad : {"\xe0\x80\xaf", "\xed\xa0\x80", "\xf4\x90\x80\x80", "\xf5\x80\x80", "\t\xff"}) {
    CAPTURE(bad);
    auto r = lintBody("  message \"a" + bad + "\"\n");
    CHECK_DIAGS(r, {"t.seq:2:11: error: string is not valid UTF-8 text [E-utf8]"});
  }
  CHECK(labseq::lang::firstUnprintable("caf\xc3\xa9 ok\t") == std::string_view::npos);
  CHECK(labseq::lang::firstUnprintable("caf\xc3\xa9 \xfc" "ber") == 6);
  CHECK(labseq::lang::firstUnprintable("a\x1b[0m") == 1);
  auto ok = lintBody("  message \"\xef\xbf\xbd \xf0\x9f\x94\xac \xed\x9f\xbf\tend\"\n");  // U+FFFD, U+1F52C, U+D7FF
  CHECK(ok.errors == 0);
}

TEST_CASE("NUL bytes") {
  std::string s = "function F\n  open";
  s += '\0';
  s += "\n  clo";
  s += '\0';
  s += "se\nend\n";
  auto r = lint(s);
  CHECK_DIAGS(r, {"t.seq:2:7: error: NUL byte in the script [E-char]",
               "t.seq:3:3: error: unknown command 'clo' [E-unknown-command]",
               "t.seq:3:6: error: NUL byte in the script [E-char]"});
}

TEST_CASE("unterminated strings") {
  CHECK_DIAGS(lintBody("  message \"hello\n  message \"a\\\"\n  fail \"x\n"), {"t.seq:2:11: error: unterminated string: a string ends on its own line with \" [E-string]",
               "t.seq:3:11: error: unterminated string: a string ends on its own line with \" [E-string]",
               "t.seq:4:8: error: unterminated string: a string ends on its own line with \" [E-string]"});
  CHECK_DIAGS(lint("function F\n  message \"abc"), {"t.seq:2:11: error: unterminated string: a string ends on its own line with \" [E-string]",
               "t.seq:2:15: error: function 'F' (opened at line 1) is missing its 'end' at the end of the file [E-syntax]",
               "t.seq:1:10: note: function 'F' opens here"});
}

TEST_CASE("empty and whitespace-only files") {
  auto r = lintFiles({{"a.seq", ""}, {"b.seq", "\n\n   \n# c\n"}, {"c.seq", "\\"}});
  CHECK_DIAGS(r, {"c.seq:1:1: error: unexpected character '\\' [E-char]"});
}

TEST_CASE("CRLF line endings") {
  auto r = lint("function F\r\n  open\r\n  opne\r\nend\r\n");
  CHECK_DIAGS(r, {"t.seq:3:3: error: unknown command 'opne' (did you mean 'open'?) [E-unknown-command]"});
}

TEST_CASE("a file that vanishes before it is read") {
  TempDir dir;
  dir.write("gone.seq", "function F\nend\n");
  labseq::Database db({dir.file("gone.seq")}, standardTable());
  REQUIRE(db.refresh());
  std::filesystem::remove(dir.file("gone.seq"));
  CHECK_FALSE(db.refresh());
  CHECK(db.program() == nullptr);
  REQUIRE(db.lastGood() != nullptr);
  std::string text = stripDir(formatDiags(db), dir.path());
  CHECK(text.find("[E-io]") != std::string::npos);
  CHECK(text.find("gone.seq") != std::string::npos);
  // Back again: recovers.
  dir.write("gone.seq", "function F\nend\n");
  CHECK(db.refresh());
}

TEST_CASE("a file removed from a scanned directory disappears from the database") {
  TempDir dir;
  dir.write("a.seq", "function A\nend\n");
  dir.write("b.seq", "function B\n  call A\nend\n");
  labseq::Database db({dir.path()}, standardTable());
  REQUIRE(db.refresh());
  std::filesystem::remove(dir.file("a.seq"));
  CHECK_FALSE(db.refresh());
  auto lines = headerLines(stripDir(formatDiags(db), dir.path()));
  CHECK_DIAGS(fromLines(lines), {"b.seq:2:8: error: unknown function 'A' (did you mean 'B'?) [E-unknown-function]"});
}

TEST_CASE("a directory named x.seq is walked, not read") {
  TempDir dir;
  std::filesystem::create_directories(dir.file("x.seq"));
  dir.write("x.seq/inner.seq", "function Inner\nend\n");
  labseq::Database db({dir.path(), dir.file("x.seq")}, standardTable());
  REQUIRE_NOTHROW(db.refresh());
  CHECK(db.diagnostics().all().empty());
  CHECK(db.declarations().find("Inner") != nullptr);
  CHECK(db.declarations().functions().size() == 1);  // found twice, entered once
}

// A file that cannot be read is reported under its own path, with no line: it is about the whole file.
TEST_CASE("a missing root is reported under its own path") {
  TempDir dir;
  labseq::Database db({dir.file("missing.seq")}, standardTable());
  REQUIRE_NOTHROW(db.refresh());
  auto lines = headerLines(stripDir(formatDiags(db), dir.path()));
  REQUIRE(lines.size() == 1);
  CHECK(lines[0].rfind("missing.seq:", 0) == 0);
  CHECK(lines[0] == "missing.seq: error: cannot read the file: No such file or directory [E-io]");
}

TEST_CASE("a directory given as a single file root") {
  TempDir dir;
  std::filesystem::create_directories(dir.file("d.seq"));
  labseq::Database db({dir.file("d.seq") + "/"}, standardTable());
  REQUIRE_NOTHROW(db.refresh());
  CHECK(db.diagnostics().errorCount() == 0);
}

// Every one is recorded (a file gives at most a few a line, so memory follows the input's size).
TEST_CASE("many errors are all counted and recorded") {
  std::string s = "function F\n";
  for (int i = 0; i < 5000; ++i) s += "  opne\n";
  s += "end\n";
  auto r = lint(s);
  CHECK(r.errors == 5000);
  CHECK(r.lines.size() == 5000);
}

TEST_CASE("the lexer reaches end of file on every prefix of a script") {
  std::string s = std::string(kDecls) + "function F(at: device)\n  fmove [CTRL, fz=-5N] inv(at.lid) * lidgrip\n  message \"x\"\nend\n";
  for (std::size_t n = 0; n <= s.size(); ++n) {
    labseq::lang::SourceFile f("p.seq", s.substr(0, n));
    labseq::lang::Diagnostics d;
    labseq::lang::Lexer lex(f, 0, d);
    int count = 0;
    labseq::lang::Loc loc;
    while (labseq::fuzz::nextToken(lex, loc)) REQUIRE(++count < 10000);
    labseq::lang::Diagnostics pd;
    REQUIRE_NOTHROW((void)labseq::lang::parseFile(f, 0, pd));
  }
}

TEST_CASE("a symbolic link loop in the tree ends") {
  TempDir dir;
  dir.write("a.seq", "function A\nend\n");
  std::filesystem::create_directory_symlink(".", dir.file("loop"));
  labseq::Database db({dir.path()}, standardTable());
  REQUIRE_NOTHROW(db.refresh());
  CHECK(db.declarations().find("A") != nullptr);
}

// The walk visits each directory once, so a symbolic link loop is entered once.
TEST_CASE("a file reached through a symbolic link loop is entered once") {
  TempDir dir;
  dir.write("a.seq", "function A\nend\n");
  std::filesystem::create_directory_symlink(".", dir.file("loop"));
  labseq::Database db({dir.path()}, standardTable());
  db.refresh();
  CHECK(db.diagnostics().errorCount() == 0);
  CHECK(db.stats().filesSeen == 1);
}

// Found by fuzz_lint (test/fuzz/corpus/regression-bad-param-kind.seq): a function whose parameter
// kind is unknown is refused by the compiler without a diagnostic of its own (the declarations
// reported it); the whole run must still end in diagnostics.
TEST_CASE("fuzz: a bad parameter kind, NUL bytes and a broken device block") {
  std::string text("trsf lidgrip = 0 0 120mm 0 180deg 0\ntrsf disp = 0 0 0 0 0 0\ncolor blue angle 215deg\ndevice centri\353uge\n  station 4.20m 1.35m 90deg\n  frame lid 0 0 100mm 0 0 0\nenstationd\nfunction Hold(at: detice, depth: length, t: trsf)\n  \000\000\000\000\000\000\000\000centrifuge * lidgrip\n  message \"done \\\"ok\\\"\"\n  wait 2s\nend\n", 288);
  LintResult r;
  REQUIRE_NOTHROW(r = lintFiles({{"t.seq", text}}));
  CHECK_DIAGS(r, {"t.seq:4:14: error: non-ASCII byte \\xeb outside a string or comment [E-utf8]",
               "t.seq:4:15: error: syntax error, unexpected name, expecting end of line [E-syntax]",
               "t.seq:7:1: error: unknown device property 'enstationd' (known: station, base, frame, kind, model, slots, clearance, runtime, capacity, surface, window) [E-device]",
               "t.seq:8:1: error: device 'centri' (opened at line 4) is missing its 'end' before this line [E-syntax]",
               "t.seq:4:8: note: device 'centri' opens here",
               "t.seq:8:19: error: unknown parameter kind 'detice' (known: trsf device color length angle time force torque number) [E-param]",
               "t.seq:9:3: error: NUL byte in the script [E-char]",
               "t.seq:9:4: error: NUL byte in the script [E-char]",
               "t.seq:9:5: error: NUL byte in the script [E-char]",
               "t.seq:9:6: error: NUL byte in the script [E-char]",
               "t.seq:9:7: error: NUL byte in the script [E-char]",
               "t.seq:9:8: error: NUL byte in the script [E-char]",
               "t.seq:9:9: error: NUL byte in the script [E-char]",
               "t.seq:9:10: error: NUL byte in the script [E-char]",
               "t.seq:9:22: error: syntax error, unexpected * [E-syntax]"});
}
