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
  CHECK_DIAGS(lint("function F\n  open\n"), {"t.seq:3:1: error: function 'F' (opened at line 1) is missing its 'end' at the end of the file [E-syntax]",
                                             "t.seq:1:10: note: function 'F' opens here"});
}

// The next declaration closes a block left open: the rest of the file is checked as written.
TEST_CASE("a missing end in mid-file names the open block and where it opened") {
  auto r = lint("function F\n  open\nfunction G\n  close\n  opne\nend\nfunction H\n  call G\nend\n");
  CHECK_DIAGS(r, {"t.seq:3:1: error: function 'F' (opened at line 1) is missing its 'end' before this line [E-syntax]",
                  "t.seq:1:10: note: function 'F' opens here",
                  "t.seq:5:3: error: unknown command 'opne' (did you mean 'open'?) [E-unknown-command]"});
  CHECK(r.errors == 2);
}

TEST_CASE("a device block without end before a function") {
  CHECK_DIAGS(lint("device fridge2\n  station 1m 2m 0deg\nfunction F\n  message \"hi\"\nend\n"),
              {"t.seq:3:1: error: device 'fridge2' (opened at line 1) is missing its 'end' before this line [E-syntax]",
               "t.seq:1:8: note: device 'fridge2' opens here"});
}

TEST_CASE("End with a capital gets a did you mean") {
  CHECK_DIAGS(lint("function F\n  open\nEnd\nfunction G\nend\n"),
              {"t.seq:3:1: error: unknown command 'End' (did you mean 'end'?) [E-unknown-command]",
               "t.seq:4:1: error: function 'F' (opened at line 1) is missing its 'end' before this line [E-syntax]",
               "t.seq:1:10: note: function 'F' opens here"});
  CHECK_DIAGS(lint("device d\n  station 1m 2m 0deg\nEnd\n"),
              {"t.seq:3:1: error: unknown device property 'End' (known: station, base, frame, kind, model, slots, clearance, runtime, capacity, surface, window) (did you mean 'end'?) [E-device]",
               "t.seq:4:1: error: device 'd' (opened at line 1) is missing its 'end' at the end of the file [E-syntax]",
               "t.seq:1:8: note: device 'd' opens here"});
}

// The token the lexer uses to close a block is not among the expected ones.
TEST_CASE("a statement that does not start with a command word") {
  CHECK_DIAGS(lintBody("  5mm\n"), {"t.seq:2:3: error: syntax error, unexpected number, expecting end of line or name or end [E-syntax]"});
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

TEST_CASE("a comment after a line continuation") {
  auto r = lintBody("  move centrifuge \\   # the lid side\n     * lidgrip\n");
  CHECK_DIAGS(r, {});
  CHECK(r.ok);
}

TEST_CASE("non-ASCII units say what to write") {
  CHECK_DIAGS(lint("trsf t = 0 0 0 0 0 90\u00b0\n"), {"t.seq:1:20: error: unknown unit '\u00b0': write 90deg [E-unit]"});
  CHECK_DIAGS(lintBody("  mobile forward 5\u00b5m\n"), {"t.seq:2:18: error: unknown unit '\u00b5m': write 0.005mm [E-unit]"});
  CHECK_DIAGS(lintBody("  mobile forward 5\u03bcm\n"), {"t.seq:2:18: error: unknown unit '\u03bcm': write 0.005mm [E-unit]"});
  CHECK_DIAGS(lintBody("  mobile forward 5\u00e9\n"), {"t.seq:2:18: error: unknown unit '\u00e9' (known: m cm mm deg rad s ms min N Nm) [E-unit]"});
}

TEST_CASE("a space between a number and its unit") {
  CHECK_DIAGS(lintBody("  mobile forward -300 mm\n  wait 5 s\n"), {"t.seq:2:18: error: no space between the number and its unit: write -300mm [E-unit]",
                                                              "t.seq:3:8: error: no space between the number and its unit: write 5s [E-unit]"});
  CHECK_DIAGS(lint("trsf t = 0 0 120 mm 0 0 0\n"), {"t.seq:1:14: error: no space between the number and its unit: write 120mm [E-unit]"});
  CHECK(lintBody("  callif TRANS lidgrip < 5mm F\n").lines.size() == 1);  // a name after a number with its unit is not one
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
               "t.seq:3:12: error: syntax error, unexpected end of line, expecting name or ) [E-syntax]"});
}

// A header's syntax error leaves its block open: the body is still checked for syntax, the
// function is declared (a call to it is not an unknown function) and the rest of the file is checked.
TEST_CASE("the body of a function with a malformed header is still checked") {
  CHECK_DIAGS(lint("function F(at device)\n  move at *\nend\nfunction G\n  call F\n  opne\nend\n"),
              {"t.seq:1:15: error: syntax error, unexpected device, expecting : [E-syntax]",
               "t.seq:2:12: error: syntax error, unexpected end of line, expecting name [E-syntax]",
               "t.seq:6:3: error: unknown command 'opne' (did you mean 'open'?) [E-unknown-command]"});
  CHECK_DIAGS(lint("function\n  opne(\nend\ndevice\nend\nfunction G\n  opne\nend\n"),
              {"t.seq:1:9: error: syntax error, unexpected end of line, expecting name [E-syntax]",
               "t.seq:2:7: error: syntax error, unexpected ( [E-syntax]",
               "t.seq:4:7: error: syntax error, unexpected end of line, expecting name [E-syntax]",
               "t.seq:7:3: error: unknown command 'opne' (did you mean 'open'?) [E-unknown-command]"});
}
