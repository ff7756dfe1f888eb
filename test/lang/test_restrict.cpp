// Site rules: `restrict F REQUIRES ... CHANGES ...` tightens Table II without editing it.
#include <doctest/doctest.h>

#include <filesystem>
#include <fstream>

#include "builtins/standard.hpp"
#include "lang/statecheck.hpp"
#include "runtime/database.hpp"

namespace fs = std::filesystem;
using namespace labseq;

namespace {

struct SiteDb {
  fs::path dir;
  vm::BuiltinTable table;
  std::unique_ptr<Database> db;
  explicit SiteDb(const std::string& rules) {
    dir = fs::temp_directory_path() / ("labseq-site-" + std::to_string(::getpid()));
    fs::remove_all(dir);
    fs::create_directories(dir);
    std::ofstream(dir / "site.seq") << rules;
    builtins::registerStandard(table, nullptr);
    db = std::make_unique<Database>(std::vector<std::string>{"scripts", "stdlib", dir.string()}, table);
    db->setAnalysis(lang::checkStateMachine);
    db->refresh();
  }
  ~SiteDb() { fs::remove_all(dir); }
  uint32_t fn(const char* name) { return static_cast<uint32_t>(db->program()->findFunction(name)); }
};

}  // namespace

TEST_CASE("a restriction adds to a function's rule and rejects a sequence Table II alone accepts") {
  // The pipette may only be used once the tube has been at the sampler.
  SiteDb s("attribute sampled in {no, yes} = no\n"
           "restrict TakeTubeSampler CHANGES sampled=yes\n"
           "restrict HoldTubePipette REQUIRES sampled=yes\n");
  REQUIRE(s.db->program());
  const vm::Program& p = *s.db->program();
  const vm::Function& hold = *p.functions[s.fn("HoldTubePipette")];
  CHECK(hold.rule.requires_.size() == 3);  // holding, gripper from Table II; sampled from the site
  lang::StateChecker checker(p);
  std::vector<uint32_t> ok, skipSampler;
  for (const char* c : {"UnparkCharger", "PickTubeStorage", "HoldTubeSampler", "TakeTubeSampler", "HoldTubePipette"}) ok.push_back(s.fn(c));
  for (const char* c : {"UnparkCharger", "PickTubeStorage", "HoldTubePipette"}) skipSampler.push_back(s.fn(c));
  CHECK(checker.checkCalls(ok) == 0);
  CHECK(checker.checkCalls(skipSampler) == 3);
}

TEST_CASE("a restriction that contradicts the checkstate or names no function is an error") {
  SiteDb s("restrict PlaceCedexWaste REQUIRES gripper=nunc\nrestrict Nope REQUIRES holding=false\n");
  CHECK_FALSE(s.db->program());
  std::vector<std::string> messages;
  for (const auto& d : s.db->diagnostics().all()) messages.push_back(d.message);
  CHECK(std::find(messages.begin(), messages.end(),
                  "restrict PlaceCedexWaste: gripper=nunc contradicts gripper=cedex already in its REQUIRES") != messages.end());
  CHECK(std::find(messages.begin(), messages.end(), "restrict names an unknown function 'Nope'") != messages.end());
}

TEST_CASE("a restriction gives a function without checkstate a rule tested before its first statement") {
  SiteDb s("function Inspect\n  message \"looking\"\nend\nrestrict Inspect REQUIRES holding=false\n");
  REQUIRE(s.db->program());
  const vm::Function& fn = *s.db->program()->functions[s.fn("Inspect")];
  REQUIRE(fn.hasRule);
  CHECK(fn.code.front().op == vm::Op::CHECKSTATE);
}
