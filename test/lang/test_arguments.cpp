// Arguments: arity, kinds, units, force clauses, keywords, strings, parameters.
#include "test/lang/lint_helper.hpp"

using namespace labseq::test;

TEST_CASE("arity") {
  CHECK_DIAGS(lintBody("  move\n  open centrifuge\n  settrsf disp\n  multtrsf disp\n  newtrsf\n"), {"t.seq:2:3: error: move is missing its target (position equation) [E-arity]",
               "t.seq:3:8: error: too many arguments: open takes 0 [E-arity]",
               "t.seq:4:15: error: settrsf is missing its coordspec or transform (coordspec or trsf) [E-arity]",
               "t.seq:5:3: error: multtrsf takes two transforms: multtrsf a b sets a to a * b [E-arity]",
               "t.seq:6:3: error: newtrsf needs a transform name first [E-arity]"});
}

TEST_CASE("arity of a call with parameters") {
  CHECK_DIAGS(lint("function Hold(at: device, depth: length)\nend\n"
                   "function F\n  call Hold centrifuge\n  call Hold centrifuge 35mm 1mm\n  call\nend\n"),
              {"t.seq:4:13: error: function 'Hold' takes 2 arguments, given 1 [E-arity]",
               "t.seq:5:13: error: function 'Hold' takes 2 arguments, given 3 [E-arity]",
               "t.seq:6:3: error: call needs the name of a function [E-arity]"});
}

TEST_CASE("callif arity and shape") {
  CHECK_DIAGS(lint("function G\nend\nfunction F\n  callif TRANS disp < 1mm\n  callif SIDE disp < 1mm G\n"
                   "  callif TRANS disp = 1mm G\nend\n"),
              {"t.seq:4:3: error: callif takes TRANS|ROT <trsf> <op> <limit> <function> [arguments] [E-arity]",
               "t.seq:5:10: error: callif starts with TRANS (distance of the translation) or ROT (rotation angle) [E-callif]",
               "t.seq:6:3: error: callif takes TRANS|ROT <trsf> <op> <limit> <function> [arguments] [E-arity]"});
}

TEST_CASE("kinds: a color where a device is expected and the like") {
  CHECK_DIAGS(lintBody("  mobile move blue\n  centerregion centrifuge disp centrifuge\n  confirmmodel centrifuge blue\n"
                       "  move blue\n  pushspeed disp\n  popspeed\n"),
              {"t.seq:2:15: error: 'blue' is a color, but device must be a device [E-kind]",
               "t.seq:3:16: error: 'centrifuge' is a device, but color must be a color [E-kind]",
               "t.seq:4:27: error: 'blue' is a color, but displacement must be a trsf [E-kind]",
               "t.seq:5:8: error: 'blue' is a color; a position equation multiplies transforms and devices [E-kind]",
               "t.seq:6:13: error: 'disp' is a transform, but scale must be a number [E-kind]"});
}

TEST_CASE("units: a plain number for a length, a length for an angle, 0 accepted") {
  auto r = lintBody("  mobile forward 120\n  mobile forward 0\n  mobile forward 12cm\n  settrsf disp 0 0 120 0 0 0\n"
                    "  settrsf disp 0 0 0 120mm 0 0\n  wait 2mm\n  pushspeed 5mm\n  popspeed\n");
  CHECK_DIAGS(r, {"t.seq:2:18: error: a plain number where distance (a length) is expected: write it with a unit [E-unit]",
               "t.seq:5:20: error: a plain number where z (a length) is expected: write it with a unit [E-unit]",
               "t.seq:6:22: error: a length where rx (an angle) is expected [E-unit]",
               "t.seq:7:8: error: a length where time (a time) is expected [E-unit]",
               "t.seq:8:13: error: a length where scale (a plain number) is expected [E-unit]"});
}

// A pushspeed whose argument has an error still counts for the balance: no second, spurious E-speed.
TEST_CASE("a pushspeed with a bad argument still counts for the balance") {
  CHECK_DIAGS(lintBody("  pushspeed 5mm\n  popspeed\n"),
              {"t.seq:2:13: error: a length where scale (a plain number) is expected [E-unit]"});
}

TEST_CASE("units in declarations") {
  CHECK_DIAGS(lintFiles({{"a.seq", "trsf t = 0 0 120 0 120mm 0\ncolor red angle 215\ntrsf u = 1m 2m\n"}}), {"a.seq:1:14: error: a plain number where z (a length) is expected: write it with a unit [E-unit]",
               "a.seq:1:20: error: a length where ry (an angle) is expected [E-unit]",
               "a.seq:2:17: error: a plain number where the color's angle (an angle) is expected: write it with a unit [E-unit]",
               "a.seq:3:10: error: a coordspec has six values x y z rx ry rz, found 2 [E-coordspec]"});
}

TEST_CASE("callif limit units") {
  CHECK_DIAGS(lint("function G\nend\nfunction F\n  callif TRANS disp < 5deg G\n  callif ROT disp >= 5mm G\n"
                   "  callif ROT disp > 0 G\n  callif TRANS disp <= 2mm G\nend\n"),
              {"t.seq:4:23: error: an angle where the translation limit (a length) is expected [E-unit]",
               "t.seq:5:22: error: a length where the rotation limit (an angle) is expected [E-unit]"});
}

TEST_CASE("arguments passed to parameters are checked by kind and unit") {
  CHECK_DIAGS(lint("function Hold(at: device, depth: length, t: trsf)\n  mobile forward depth\n  wait depth\n"
                   "  mobile move at\n  move at * t\nend\n"
                   "function F\n  call Hold centrifuge 35mm disp\n  call Hold centrifuge 35 disp\n"
                   "  call Hold blue 35mm disp\n  call Hold centrifuge 35mm centrifuge\nend\n"),
              {"t.seq:3:8: error: 'depth' is a length parameter, but time must be a time [E-kind]",
               "t.seq:9:24: error: a plain number where depth (a length) is expected: write it with a unit [E-unit]",
               "t.seq:10:13: error: 'blue' is a color, but at must be a device [E-kind]",
               "t.seq:11:29: error: 'centrifuge' is a device, but t must be a trsf [E-kind]"});
}

TEST_CASE("force clauses") {
  CHECK(lintBody("  fmove [CTRL, fz=-5N] [ABORT, fz=15N, f=30N] centrifuge * lidgrip\n  fmove [ABORT, t=2Nm] lidgrip\n").ok);
  CHECK_DIAGS(lintBody("  fmove [CTRL] lidgrip\n  fmove [CTRL, fw=1N] lidgrip\n  fmove [CTRL, fz=5Nm] lidgrip\n"
                       "  fmove [CTRL, tx=1N] lidgrip\n  fmove [ABORT, fz=0] lidgrip\n  fmove [ABORT, fz=-1N] lidgrip\n"
                       "  fmove [CTRL, fz=1N, fz=2N] lidgrip\n  fmove [CTRL, f=1N] lidgrip\n  fmove [ABORT] lidgrip\n"),
              {"t.seq:2:9: error: [CTRL, ...] needs at least one axis, e.g. [CTRL,fz=-5N] [E-force]",
               "t.seq:3:16: error: unknown axis 'fw' (known: fx fy fz tx ty tz) [E-force]",
               "t.seq:4:19: error: a torque where fz (a force) is expected [E-unit]",
               "t.seq:5:19: error: a force where tx (a torque) is expected [E-unit]",
               "t.seq:6:20: error: an abort limit must be greater than zero [E-force]",
               "t.seq:7:20: error: an abort limit must be greater than zero [E-force]",
               "t.seq:8:23: error: axis 'fz' is given twice [E-force]",
               "t.seq:9:16: error: unknown axis 'f' (known: fx fy fz tx ty tz) [E-force]",
               "t.seq:10:9: error: [ABORT, ...] needs at least one limit, e.g. [ABORT,fz=15N] [E-force]"});
}

TEST_CASE("force clauses in the wrong order or with an unknown head") {
  CHECK_DIAGS(lintBody("  fmove [ABORT, fz=1N] [CTRL, fz=-1N] lidgrip\n  fmove [FOO, fz=1N] lidgrip\n  fmove [CTRL, fz=5] lidgrip\n"), {"t.seq:2:24: error: expected a position equation such as centrifuge * disp * lidgrip [E-kind]",
               "t.seq:3:9: error: expected a position equation such as centrifuge * disp * lidgrip [E-kind]",
               "t.seq:4:19: error: a plain number where fz (a force) is expected: write it with a unit [E-unit]"});
}

TEST_CASE("keywords and strings") {
  CHECK_DIAGS(lintBody("  selectslot centrifuge EMPTY disp\n  message hello\n  fail\n"), {"t.seq:2:25: error: expected FREE|FULL for the FREE|FULL, found 'EMPTY' [E-kind]",
               "t.seq:3:11: error: message expects a \"text\" for its text [E-kind]",
               "t.seq:4:3: error: fail is missing its reason (string) [E-arity]"});
  CHECK(lintBody("  selectslot centrifuge FREE disp\n  message \"hello \\\"you\\\"\"\n").ok);
}

// What pushspeed and wait refuse at run time whatever the state, lint refuses first.
TEST_CASE("constant arguments outside what the command accepts") {
  CHECK_DIAGS(lintBody("  pushspeed 2\n  popspeed\n  pushspeed 0\n  popspeed\n  wait -5s\n"),
              {"t.seq:2:13: error: pushspeed: the scale must be greater than 0 and at most 1, found 2 [E-range]",
               "t.seq:4:13: error: pushspeed: the scale must be greater than 0 and at most 1, found 0 [E-range]",
               "t.seq:6:8: error: wait: the time must be at least 0 s, found -5 s [E-range]"});
  CHECK(lintBody("  pushspeed 1\n  pushspeed 0.25\n  popspeed\n  popspeed\n  wait 0s\n  wait 2min\n").ok);
}
