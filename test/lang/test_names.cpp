// Names: unknown command, function, transform, device, color, attribute, value, frame; duplicates.
#include <chrono>

#include "test/lang/lint_helper.hpp"

using namespace labseq::test;

TEST_CASE("unknown command, with a suggestion") {
  CHECK_DIAGS(lintBody("  opne\n"), {"t.seq:2:3: error: unknown command 'opne' (did you mean 'open'?) [E-unknown-command]"});
  CHECK_DIAGS(lintBody("  frobnicate centrifuge\n"), {"t.seq:2:3: error: unknown command 'frobnicate' [E-unknown-command]"});
}

TEST_CASE("unknown sub-command") {
  CHECK_DIAGS(lintBody("  mobile fly centrifuge\n"), {"t.seq:2:10: error: unknown sub-command 'mobile fly' (known: move, forward) [E-unknown-command]"});
  CHECK_DIAGS(lintBody("  arm\n"), {"t.seq:2:3: error: arm needs a sub-command: start, stop, approach, retreat [E-arity]"});
}

TEST_CASE("unknown function") {
  CHECK_DIAGS(lint("function Grip\nend\nfunction F\n  call Grpi\n  call Nothing\n  call blue\nend\n"), {"t.seq:4:8: error: unknown function 'Grpi' (did you mean 'Grip'?) [E-unknown-function]",
               "t.seq:5:8: error: unknown function 'Nothing' [E-unknown-function]",
               "t.seq:6:8: error: 'blue' is a color, not a function [E-unknown-function]"});
}

TEST_CASE("unknown transform") {
  CHECK_DIAGS(lintBody("  settrsf lidgrp 0 0 0 0 0 0\n  multtrsf disp nodisp\n"), {"t.seq:2:11: error: unknown transform 'lidgrp' (did you mean 'lidgrip'?) [E-unknown-trsf]",
               "t.seq:3:17: error: unknown transform 'nodisp' (did you mean 'disp'?) [E-unknown-trsf]"});
}

TEST_CASE("unknown device") {
  CHECK_DIAGS(lintBody("  mobile move centrifug\n  confirmmodel fridge disp\n"), {"t.seq:2:15: error: unknown device 'centrifug' (did you mean 'centrifuge'?) [E-unknown-device]",
               "t.seq:3:16: error: unknown device 'fridge' [E-unknown-device]"});
}

TEST_CASE("unknown color") { CHECK_DIAGS(lintBody("  centerregion bleu disp centrifuge\n"), {"t.seq:2:16: error: unknown color 'bleu' (did you mean 'blue'?) [E-unknown-color]"}); }

TEST_CASE("unknown attribute and attribute value (typo holding=pipete)") {
  CHECK_DIAGS(lintBody("  checkstate REQUIRES holding=pipete CHANGES holdin=false\n"), {"t.seq:2:31: error: 'pipete' is not a value of attribute 'holding' {false, charger, sampler, pipette, scanner} (did you mean 'pipette'?) [E-unknown-value]",
               "t.seq:2:46: error: unknown attribute 'holdin' (did you mean 'holding'?) [E-unknown-attribute]"});
}

TEST_CASE("unknown frame and unknown name in a position equation") {
  CHECK_DIAGS(lintBody("  move centrifuge.lidd\n  move centrifuge * nothing\n  move disp.x\n"), {"t.seq:2:19: error: device 'centrifuge' has no frame 'lidd' (did you mean 'lid'?) [E-unknown-frame]",
               "t.seq:3:21: error: unknown name 'nothing' in a position equation (expected a transform or a device) [E-unknown-name]",
               "t.seq:4:8: error: 'disp.x': only a device has named frames [E-kind]"});
}

TEST_CASE("a name defined twice names both places") {
  CHECK_DIAGS(lintFiles({{"a.seq", "trsf grip = 0 0 0 0 0 0\nfunction F\nend\n"},
                         {"b.seq", "trsf grip = 0 0 1mm 0 0 0\ncolor F angle 10deg\n"}}),
              {"b.seq:1:6: error: 'grip' is already defined as a transform [E-duplicate]",
               "a.seq:1:6: note: first defined here",
               "b.seq:2:7: error: 'F' is already defined as a function [E-duplicate]",
               "a.seq:2:10: note: first defined here"});
}

// "already defined as an attribute": the article fits the kind.
TEST_CASE("a device named like an attribute") {
  CHECK_DIAGS(lintFiles({{"a.seq", "attribute lid in {open, closed} = open\ndevice lid\nend\n"}}),
              {"a.seq:2:8: error: 'lid' is already defined as an attribute [E-duplicate]",
               "a.seq:1:11: note: first defined here"});
}

TEST_CASE("attribute domain errors") {
  CHECK_DIAGS(lintFiles({{"a.seq", "attribute lid in {open, closed, open} = shut\nattribute x in {unknown, a} = a\n"}}), {"a.seq:1:33: error: value 'open' appears twice in the domain of 'lid' [E-domain]",
               "a.seq:1:19: note: first listed here",
               "a.seq:1:41: error: initial value 'shut' is not in the domain of 'lid' [E-domain]",
               "a.seq:2:17: error: 'unknown' is reserved: every attribute can be unknown at run time [E-domain]"});
}

TEST_CASE("parameter errors") {
  CHECK_DIAGS(lint("function G(disp: trsf)\nend\nfunction H(a: speed, a: length)\nend\n"), {"t.seq:1:12: error: parameter 'disp' hides the transform of that name [E-shadow]",
               "decl.seq:6:6: note: defined here",
               "t.seq:3:15: error: unknown parameter kind 'speed' (known: trsf device color length angle time force torque number) [E-param]",
               "t.seq:3:22: error: parameter 'a' appears twice [E-duplicate]"});
}

TEST_CASE("a function used as a command") {
  CHECK_DIAGS(lint("function UnparkCharger\n  open\nend\nfunction F\n  UnparkCharger\nend\n"),
              {"t.seq:5:3: error: unknown command 'UnparkCharger' (did you mean 'call UnparkCharger'?) [E-unknown-command]"});
}

TEST_CASE("a transform typo in a position equation gets a did you mean") {
  CHECK_DIAGS(lint("trsf scanner_window = 0 0 0 0 0 0\nfunction F\n  move scanner * scanner_windw\nend\n"),
              {"t.seq:3:18: error: unknown name 'scanner_windw' in a position equation (expected a transform or a device) (did you mean 'scanner_window'?) [E-unknown-name]"});
}

// A file added beside shipped ones redefines a name: the newer definition is the error, the
// older one the note, and the shipped uses of the name (the older meaning) give no follow-on errors.
TEST_CASE("a duplicate across files blames the newer definition, without follow-on errors") {
  TempDir dir;
  dir.write("scripts/state.seq", "attribute fridge in {closed, open} = closed\n");
  dir.write("scripts/actions/OpenFridge.seq",
            "function OpenFridge\n  checkstate REQUIRES fridge=closed CHANGES fridge=open\nend\n"
            "function CloseFridge\n  checkstate REQUIRES fridge=open CHANGES fridge=closed\nend\n");
  dir.write("scripts/mine/fridge.seq", "device fridge\n  station 1m 2m 0deg\n  frame door 0 0 0 0 0 0\nend\n"
                                       "function Mine\n  move fridge.door\nend\n");
  namespace fs = std::filesystem;
  const auto now = fs::file_time_type::clock::now();
  fs::last_write_time(dir.file("scripts/state.seq"), now - std::chrono::hours(48));
  fs::last_write_time(dir.file("scripts/actions/OpenFridge.seq"), now - std::chrono::hours(48));
  fs::last_write_time(dir.file("scripts/mine/fridge.seq"), now);
  labseq::Database db({dir.path() + "/scripts"}, standardTable());
  db.refresh();
  CHECK(headerLines(stripDir(formatDiags(db), dir.path())) ==
        std::vector<std::string>{"scripts/mine/fridge.seq:1:8: error: 'fridge' is already defined as an attribute [E-duplicate]",
                                 "scripts/state.seq:1:11: note: first defined here"});
  CHECK(db.diagnostics().errorCount() == 1);

  // Made older than the shipped file, the added one is the first definition.
  fs::last_write_time(dir.file("scripts/mine/fridge.seq"), now - std::chrono::hours(72));
  labseq::Database older({dir.path() + "/scripts"}, standardTable());
  older.refresh();
  CHECK(headerLines(stripDir(formatDiags(older), dir.path())) ==
        std::vector<std::string>{"scripts/state.seq:1:11: error: 'fridge' is already defined as a device [E-duplicate]",
                                 "scripts/mine/fridge.seq:1:8: note: first defined here"});
  CHECK(older.diagnostics().errorCount() == 1);
}
