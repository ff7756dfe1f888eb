// Syntax errors: every one reported with file:line:col, the checker recovers at the next line.
#include "test/lang/lint_helper.hpp"

using namespace labseq::test;

TEST_CASE("several syntax errors in one file are all reported and checking goes on") {
  auto r = lint(
      "function F\n"
      "  move centrifuge *\n"
      "  open\n"
      "  move = lidgrip\n"
      "  opne\n"
      "end\n"
      "function G\n"
      "  close )\n"
      "end\n");
  CHECK_DIAGS(r, {"t.seq:2:20: error: syntax error, unexpected end of line, expecting name [E-syntax]",
               "t.seq:4:8: error: syntax error, unexpected = [E-syntax]",
               "t.seq:5:3: error: unknown command 'opne' (did you mean 'open'?) [E-unknown-command]",
               "t.seq:8:9: error: syntax error, unexpected ) [E-syntax]"});
  CHECK_FALSE(r.ok);
}

TEST_CASE("a function without end") {
  CHECK_DIAGS(lint("function F\n  open\n"), {"t.seq:3:1: error: syntax error, unexpected end of file, expecting end of line or name or end (a function or device block is missing its 'end') [E-syntax]"});
}

TEST_CASE("top-level garbage is skipped to the next line") {
  auto r = lint("foo bar\nfunction F\n  opne\nend\n");
  CHECK_DIAGS(r, {"t.seq:1:1: error: syntax error, unexpected name [E-syntax]",
               "t.seq:3:3: error: unknown command 'opne' (did you mean 'open'?) [E-unknown-command]"});
}

TEST_CASE("bad attribute declaration") {
  CHECK_DIAGS(lint("attribute lid in {open closed} = open\n"), {"t.seq:1:24: error: syntax error, unexpected name, expecting } or , [E-syntax]"});
  CHECK_DIAGS(lint("attribute lid in {open, closed}\n"), {"t.seq:1:32: error: syntax error, unexpected end of line, expecting = [E-syntax]"});
}

TEST_CASE("unexpected characters") {
  CHECK_DIAGS(lintBody("  open $\n  close @\n"), {"t.seq:2:8: error: unexpected character '$' [E-char]",
               "t.seq:3:9: error: unexpected character '@' [E-char]"});
}

TEST_CASE("line continuation and comments") {
  auto r = lintBody("  move centrifuge \\\n     * lidgrip   # comment\n  # only a comment\n\n  open\n");
  CHECK_DIAGS(r, {});
  CHECK(r.ok);
}

// Only the unknown unit is reported, not also "a plain number where a length is expected".
TEST_CASE("unknown unit") {
  CHECK_DIAGS(lintBody("  mobile forward 120km\n"), {"t.seq:2:18: error: unknown unit 'km' (known: m cm mm deg rad s ms min N Nm) [E-unit]"});
}

TEST_CASE("only inv() exists in a position equation") { CHECK_DIAGS(lintBody("  move foo(lidgrip)\n"), {"t.seq:2:8: error: unknown function 'foo' in a position equation; only inv(...) exists [E-syntax]"}); }

TEST_CASE("nesting deeper than the limit") {
  std::string deep = "  move ";
  for (int i = 0; i < 33; ++i) deep += "inv(";
  deep += "lidgrip";
  for (int i = 0; i < 33; ++i) deep += ")";
  CHECK_DIAGS(lintBody(deep + "\n  opne\n"), {"t.seq:2:139: error: nesting deeper than 32 levels [E-nesting]",
               "t.seq:3:3: error: unknown command 'opne' (did you mean 'open'?) [E-unknown-command]"});
  std::string ok = "  move ";
  for (int i = 0; i < 30; ++i) ok += "inv(";
  ok += "lidgrip";
  for (int i = 0; i < 30; ++i) ok += ")";
  CHECK(lintBody(ok + "\n").ok);
}

TEST_CASE("an unclosed clause") { CHECK_DIAGS(lintBody("  fmove [CTRL, fz=-5N lidgrip\n  opne\n"), {"t.seq:2:23: error: syntax error, unexpected name, expecting ] or , [E-syntax]",
               "t.seq:3:3: error: unknown command 'opne' (did you mean 'open'?) [E-unknown-command]"}); }

TEST_CASE("a malformed function header") {
  CHECK_DIAGS(lint("function F(at device)\nend\nfunction G(\nend\n"), {"t.seq:1:15: error: syntax error, unexpected device, expecting : [E-syntax]",
               "t.seq:2:1: error: syntax error, unexpected end [E-syntax]",
               "t.seq:3:12: error: syntax error, unexpected end of line, expecting name or ) [E-syntax]",
               "t.seq:4:1: error: syntax error, unexpected end [E-syntax]"});
}
