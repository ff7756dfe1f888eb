// Structure: pushspeed/popspeed balance, recursion, newtrsf scoping, checkstate placement.
#include "test/lang/lint_helper.hpp"

using namespace labseq::test;

TEST_CASE("pushspeed without popspeed") {
  CHECK_DIAGS(lintBody("  pushspeed 0.5\n  pushspeed 0.5\n  popspeed\n"), {"t.seq:5:1: error: function 'F' ends with 1 pushspeed without popspeed: the speed would stay changed after it [E-speed]",
               "t.seq:2:3: note: unbalanced pushspeed here"});
}

TEST_CASE("popspeed without pushspeed") { CHECK_DIAGS(lintBody("  popspeed\n  pushspeed 0.5\n  popspeed\n"), {"t.seq:2:3: error: popspeed without a pushspeed before it in this function [E-speed]"}); }

TEST_CASE("a pushspeed with a wrong argument still counts for the balance: no follow-on E-speed") {
  CHECK_DIAGS(lintBody("  pushspeed 50mm\n  popspeed\n"), {"t.seq:2:13: error: a length where scale (a plain number) is expected [E-unit]"});
  CHECK_DIAGS(lintBody("  pushspeed 0.5 0.2\n  popspeed\n"), {"t.seq:2:17: error: too many arguments: pushspeed takes 1 [E-arity]"});
}

TEST_CASE("balanced speed changes are accepted") {
  CHECK(lintBody("  pushspeed 0.5\n  pushspeed 0.2\n  popspeed\n  popspeed\n  pushspeed 1\n  popspeed\n").ok);
}

TEST_CASE("direct recursion") { CHECK_DIAGS(lint("function F\n  call F\nend\n"), {"t.seq:1:10: error: recursion is not allowed: F -> F [E-recursion]"}); }

TEST_CASE("indirect recursion, also through callif") {
  CHECK_DIAGS(lint("function A\n  call B\nend\nfunction B\n  callif TRANS disp < 1mm C\nend\nfunction C\n  call A\nend\n"
                   "function D\n  call A\nend\n"),
              {"t.seq:1:10: error: recursion is not allowed: A -> B -> C -> A [E-recursion]"});
}

TEST_CASE("a newtrsf is not visible in another function") {
  CHECK_DIAGS(lint("function F\n  newtrsf t 0 0 1mm 0 0 0\n  move t\nend\nfunction G\n  move t\nend\n"), {"t.seq:6:8: error: unknown name 't' in a position equation (expected a transform or a device) [E-unknown-name]"});
}

TEST_CASE("a newtrsf is not visible before its definition") {
  CHECK_DIAGS(lintBody("  move t\n  newtrsf t 0 0 1mm 0 0 0\n"), {"t.seq:2:8: error: unknown name 't' in a position equation (expected a transform or a device) [E-unknown-name]"});
}

TEST_CASE("newtrsf may not hide another name") {
  CHECK_DIAGS(lintBody("  newtrsf disp 0 0 0 0 0 0\n  newtrsf t 0 0 0 0 0 0\n  newtrsf t 0 0 0 0 0 0\n  newtrsf u 0 0 0\n"), {"t.seq:2:11: error: newtrsf 'disp' would hide a transform of that name [E-shadow]",
               "t.seq:4:11: error: newtrsf 't' would hide a transform of that name [E-shadow]",
               "t.seq:5:13: error: a coordspec has six values x y z rx ry rz, found 3 [E-coordspec]"});
}

TEST_CASE("checkstate placement and duplicates") {
  CHECK_DIAGS(lintBody("  open\n  checkstate REQUIRES holding=false CHANGES holding=charger\n  checkstate REQUIRES holding=charger CHANGES holding=false\n"), {"t.seq:3:3: error: checkstate must be the first statement of its function, before anything moves [E-checkstate]",
               "t.seq:4:3: error: a function has at most one checkstate [E-checkstate]"});
}

TEST_CASE("checkstate clause errors") {
  CHECK_DIAGS(lintBody("  checkstate holding=false\n"), {"t.seq:2:3: error: checkstate needs REQUIRES and/or CHANGES [E-checkstate]",
               "t.seq:2:14: error: write REQUIRES or CHANGES before the attribute list [E-checkstate]"});
  CHECK_DIAGS(lintBody("  checkstate\n"), {"t.seq:2:3: error: checkstate needs REQUIRES and/or CHANGES [E-checkstate]"});
  CHECK_DIAGS(lintBody("  checkstate CHANGES holding=false REQUIRES gripper=empty\n"), {"t.seq:2:36: error: REQUIRES comes before CHANGES [E-checkstate]"});
  CHECK_DIAGS(lintBody("  checkstate REQUIRES holding=false REQUIRES gripper=empty\n"), {"t.seq:2:37: error: REQUIRES appears twice [E-checkstate]"});
  CHECK_DIAGS(lintBody("  checkstate REQUIRES holding=false, holding=charger CHANGES gripper=5mm\n"), {"t.seq:2:38: error: attribute 'holding' is listed twice in REQUIRES [E-checkstate]",
               "t.seq:2:62: error: expected attribute=value after REQUIRES or CHANGES [E-checkstate]"});
}

TEST_CASE("a valid checkstate") {
  CHECK(lintBody("  checkstate REQUIRES holding=false, gripper=nunc CHANGES gripper=empty\n  open\n").ok);
}

// Table I: either list is optional (no REQUIRES: no requirement; no CHANGES: no change).
TEST_CASE("a checkstate with one list") {
  auto requiresOnly = lintBody("  checkstate REQUIRES holding=false\n  open\n");
  CHECK_DIAGS(requiresOnly, {});
  CHECK(requiresOnly.ok);
  auto changesOnly = lintBody("  checkstate CHANGES gripper=empty\n  open\n");
  CHECK_DIAGS(changesOnly, {});
  CHECK(changesOnly.ok);
}

// Values the lab would refuse or ignore, found before anything runs, with file:line.
TEST_CASE("device property values") {
  CHECK_DIAGS(lintFiles({{"a.seq", "device d\n  kind incubator\n  clearance 2\n  runtime 90mm\n  window\n  kind\n  model anything 5\nend\n"
                                   "device e\n  kind rack\n  clearance 1.5mm\n  runtime 2min\n  window 20mm\n  capacity 6\nend\n"}}),
              {"a.seq:2:8: error: unknown device kind 'incubator' (known: rack, sampler, pipette, centrifuge, cedex, fridge, scanner, waste, charger) [E-device]",
               "a.seq:3:13: error: a plain number where the clearance (a length) is expected: write it with a unit [E-unit]",
               "a.seq:4:11: error: a length where the runtime (a time) is expected [E-unit]",
               "a.seq:5:3: error: window takes a length [E-device]",
               "a.seq:6:3: error: kind takes one of: rack, sampler, pipette, centrifuge, cedex, fridge, scanner, waste, charger [E-device]"});
  CHECK_DIAGS(lintFiles({{"a.seq", "device d\n  kind centrifgue\nend\n"}}),
              {"a.seq:2:8: error: unknown device kind 'centrifgue' (known: rack, sampler, pipette, centrifuge, cedex, fridge, scanner, waste, charger) (did you mean 'centrifuge'?) [E-device]"});
}

TEST_CASE("device block errors") {
  CHECK_DIAGS(lintFiles({{"a.seq", "device d\n  station 1m 2m\n  station 1 2m 3deg\n  colour red\n  frame 0 0 0 0 0 0\n"
                                   "  frame f 0 0 0 0 0 0\n  frame f 0 0 0 0 0 0\n  base 1m 0 0\n  station 1m x 2deg\nend\n"}}),
              {"a.seq:2:3: error: station takes x y phi, e.g. station 4.20m 1.35m 90deg [E-device]",
               "a.seq:3:11: error: a plain number where the station's x (a length) is expected: write it with a unit [E-unit]",
               "a.seq:4:3: error: unknown device property 'colour' (known: station, base, frame, kind, model, slots, clearance, runtime, capacity, surface, window) [E-device]",
               "a.seq:5:3: error: a frame is declared as: frame NAME x y z rx ry rz [E-device]",
               "a.seq:7:9: error: frame 'f' is defined twice in device 'd' [E-duplicate]",
               "a.seq:8:8: error: a coordspec has six values x y z rx ry rz, found 3 [E-coordspec]",
               "a.seq:9:3: error: station takes x y phi, e.g. station 4.20m 1.35m 90deg [E-device]",
               "a.seq:9:14: error: expected a number with a unit [E-device]"});
}

TEST_CASE("the lab's scripts and stdlib: every diagnostic points at a line of a known file") {
  // The scripts are being written in parallel, so only the shape of the result is checked here;
  // `labseq lint scripts stdlib` in CI checks that they are clean.
  labseq::Database db({LABSEQ_SOURCE_DIR "/scripts", LABSEQ_SOURCE_DIR "/stdlib"}, standardTable());
  db.refresh();
  CHECK(db.declarations().functions().size() >= 22);
  for (const auto& d : db.diagnostics().all()) {
    REQUIRE(db.sources().file(d.loc.file) != nullptr);
    CHECK(d.loc.line >= 1);
    CHECK(db.sources().file(d.loc.file)->lineText(d.loc.line).size() + 1 >= d.loc.col);
  }
}
