// The database's incremental analysis against a fresh one: over a sequence of edits that break
// functions (check errors, a syntax error, recursion), repair them, move who calls whom and where
// an attribute is declared, every refresh's diagnostics are those of a database that checks the
// same files from scratch, and an edit beside errors re-analyzes only what it can affect.
#include <string>

#include "lang/statecheck.hpp"
#include "test/lang/lint_helper.hpp"

using namespace labseq::test;

namespace {

const char* kGrip = R"(function Pick
  checkstate REQUIRES gripper=empty CHANGES gripper=nunc
  close
end
function Place
  checkstate REQUIRES gripper=nunc CHANGES gripper=empty
  open
end
)";
// Sub-scripts: checked inline where they are called.
const char* kSub = R"(function Approach
  move centrifuge * lidgrip
end
function Cycle
  call Pick
  call Approach
  call Place
end
)";
// Roots and a function with a rule that calls the sub-scripts. Seq's first call fails from the
// initial state (a finding with a note at the attribute's declaration); Lone moves unguarded.
const char* kSeq = R"(function Seq
  call Place
  call Cycle
end
function Run
  checkstate REQUIRES holding=charger CHANGES holding=false
  call Cycle
  callif TRANS disp < 5mm Cycle
end
function Lone
  move centrifuge
end
)";
constexpr int kFillers = 20;

std::string fillers(int calling = -1, int broken = -1) {
  std::string text;
  for (int i = 0; i < kFillers; ++i) {
    text += "function F" + std::to_string(i) + "\n  checkstate REQUIRES holding=false CHANGES holding=sampler\n";
    text += i == broken ? "  opne\n" : "  open\n";
    if (i == calling) text += "  call Lone\n";
    text += "end\n";
  }
  return text;
}

std::string replaced(std::string text, const std::string& from, const std::string& to) {
  std::size_t at = text.find(from);
  REQUIRE(at != std::string::npos);
  return text.replace(at, from.size(), to);
}

struct Edits {
  TempDir dir;
  labseq::Database db{{dir.path()}, standardTable()};
  Edits() {
    dir.write("decl.seq", kDecls);
    dir.write("grip.seq", kGrip);
    dir.write("sub.seq", kSub);
    dir.write("seq.seq", kSeq);
    dir.write("fill.seq", fillers());
    db.setAnalysis(labseq::lang::checkStateMachine);
    db.refresh();
    REQUIRE(db.stats().functionsAnalyzed == 7 + kFillers);
  }
  std::string diagnostics() const { return stripDir(formatDiags(db), dir.path()); }
  std::string fresh() const {
    labseq::Database other({dir.path()}, standardTable());
    other.setAnalysis(labseq::lang::checkStateMachine);
    other.refresh();
    return stripDir(formatDiags(other), dir.path());
  }
  // Writes one file, refreshes, and checks the findings against a fresh check's.
  void edit(const std::string& file, const std::string& text) {
    dir.write(file, text);
    db.refresh();
    REQUIRE(db.stats().changed);
    CHECK(diagnostics() == fresh());
  }
};

bool has(const std::string& text, const std::string& what) { return text.find(what) != std::string::npos; }

}  // namespace

TEST_CASE("incremental analysis: the findings of a fresh check after every edit, broken or repaired") {
  Edits e;
  const std::string clean = e.diagnostics();
  CHECK(clean == e.fresh());
  REQUIRE(has(clean, "seq.seq:2:3: error: unsatisfied precondition at step 1 (call Place)"));
  REQUIRE(has(clean, "decl.seq:2:11: note: gripper has its initial value here"));
  REQUIRE(has(clean, "seq.seq:11:3: warning: 'move' moves the robot outside any checkstate"));

  // A sub-script broken: it, its callers and theirs lose their findings; nothing else is analyzed.
  const std::string brokenSub = replaced(kSub, "  move centrifuge", "  mvoe centrifuge");
  e.edit("sub.seq", brokenSub);
  CHECK_FALSE(e.db.stats().fullRecheck);
  CHECK(e.db.stats().functionsAnalyzed == 0);
  CHECK_FALSE(has(e.diagnostics(), "seq.seq:2:3: error: unsatisfied"));
  CHECK(has(e.diagnostics(), "seq.seq:11:3: warning: 'move'"));

  // Another file edited while it is broken: Place now requires cedex (Pick, Place and nothing else).
  const std::string cedex = replaced(kGrip, "REQUIRES gripper=nunc", "REQUIRES gripper=cedex");
  e.edit("grip.seq", cedex);
  CHECK(e.db.stats().functionsAnalyzed == 2);

  // Repaired: the sub-scripts and their two callers are analyzed again, and Cycle's second call
  // now fails under the rule changed while it was broken.
  e.edit("sub.seq", kSub);
  CHECK_FALSE(e.db.stats().fullRecheck);
  CHECK(e.db.stats().functionsAnalyzed == 4);
  CHECK(has(e.diagnostics(), "sub.seq:7:3: error: unsatisfied precondition at step 2 (call Place): REQUIRES gripper=cedex, but gripper is nunc"));

  // A root broken, then another file makes it a sub-script (F3 calls it): its warning goes; then
  // the call goes again while another filler is broken, and it is a root once more.
  e.edit("seq.seq", replaced(kSeq, "  move centrifuge\n", "  move centrifuge\n  clsoe\n"));
  e.edit("seq.seq", kSeq);
  e.edit("fill.seq", fillers(3));
  CHECK(e.db.stats().functionsAnalyzed == kFillers + 1);  // the fillers' file, and Lone, no longer a root
  CHECK_FALSE(has(e.diagnostics(), "seq.seq:11:3: warning: 'move'"));
  e.edit("fill.seq", fillers(-1, 7));
  CHECK(has(e.diagnostics(), "seq.seq:11:3: warning: 'move'"));
  e.edit("fill.seq", fillers());

  // The attributes move down a line (a comment above them: no declaration changed): the note that
  // points at gripper's initial value moves with it.
  e.edit("decl.seq", std::string("# the lab's attributes\n") + kDecls);
  CHECK_FALSE(e.db.stats().fullRecheck);
  CHECK(has(e.diagnostics(), "decl.seq:3:11: note: gripper has its initial value here"));

  // Recursion beside a check error, then a syntax error, each repaired.
  e.edit("sub.seq", replaced(brokenSub, "  call Pick\n", "  call Pick\n  call Cycle\n"));
  CHECK(has(e.diagnostics(), "E-recursion"));
  e.edit("sub.seq", replaced(kSub, "  call Pick\n", "  call Pick\n  call Cycle\n"));
  e.edit("sub.seq", kSub);
  CHECK_FALSE(has(e.diagnostics(), "E-recursion"));
  e.edit("sub.seq", replaced(kSub, "function Approach\n", "function Approach(\n"));
  e.edit("sub.seq", kSub);
  // Everything as it was: the first findings.
  e.edit("grip.seq", kGrip);
  e.edit("decl.seq", kDecls);
  CHECK(e.diagnostics() == clean);
}
