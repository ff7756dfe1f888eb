#pragma once
// The script database: a set of directory trees (and single files) of .seq files sharing one
// namespace. refresh() looks at what changed on disk since the last call (stat first, then the
// content hash), re-parses only those files, and re-checks: only the edited files' functions when
// no declaration changed, everything otherwise; the analysis then re-runs only on the functions
// whose findings the recompiled ones can change, whether or not the program has errors. Which
// files to stat comes from a TreeWatch: the ones its events name, the ones it cannot vouch for,
// or all of them after a structural change.
#include <cstdint>
#include <memory>
#include <string>
#include <unordered_map>
#include <vector>

#include "lang/analysis.hpp"
#include "lang/declarations.hpp"
#include "lang/diagnostics.hpp"
#include "runtime/vm/builtin.hpp"
#include "runtime/vm/bytecode.hpp"
#include "runtime/tree_watch.hpp"

namespace labseq {

struct RefreshStats {
  std::size_t filesSeen = 0, filesStatted = 0, filesReparsed = 0, functionsCompiled = 0, functionsAnalyzed = 0;
  bool fromEvents = false;  // the watch's events chose what to stat (no directory listing)
  bool fullRecheck = false;
  bool changed = false;
};

// Makes the analysis run after compiling (the state-machine checker: lang::checkStateMachine).
using AnalysisFactory = std::unique_ptr<lang::Analysis> (*)();

// How refresh() finds edits: a watch on the directories that names what changed (a refresh with
// nothing edited lists and stats nothing), or a listing and a stat of every file each time.
enum class ChangeDetection { Watch, StatEveryFile };

class Database {
 public:
  Database(std::vector<std::string> roots, const vm::BuiltinTable& builtins, ChangeDetection detection = ChangeDetection::Watch);
  ~Database();

  // Re-reads what changed. Returns true when the program has no errors. When it has errors, the
  // last good program stays available through lastGood() but program() is null: by default an
  // invocation is refused with the diagnostics.
  bool refresh();
  void setAnalysis(AnalysisFactory make) {
    analysis_ = make();
    analyzeEverything_ = true;
  }
  // An editor's unsaved text for one file of the database (its path as the scan names it): while
  // the overlay is set, refresh() reads this text instead of the file on disk. Both take effect at
  // the next refresh(), which re-checks as for an edit on disk. A path that is not a file of the
  // database is kept but not read.
  void setOverlay(const std::string& path, std::string text);
  void clearOverlay(const std::string& path);

  std::shared_ptr<const vm::Program> program() const { return ok_ ? program_ : nullptr; }
  std::shared_ptr<const vm::Program> lastGood() const { return lastGood_; }
  const lang::Diagnostics& diagnostics() const { return diags_; }
  const lang::SourceSet& sources() const { return sources_; }
  const lang::Declarations& declarations() const { return decls_; }
  const RefreshStats& stats() const { return stats_; }
  // Counts the refreshes that rebuilt the declarations: while it stays the same, so do the files,
  // the declared names and the functions' signatures (only their places in the text may move).
  uint64_t declarationsGeneration() const { return declarationsGeneration_; }
  const std::vector<std::string>& roots() const { return roots_; }

 private:
  struct Unit;
  bool rescan();
  bool updateEdited();
  bool update(uint32_t fileIndex, bool named);
  bool reload(Unit& unit, bool trustStat);
  // Runs the analysis on the functions whose findings changed since it last ran.
  void reanalyze();
  // The functions marked, and their callers, transitively.
  std::vector<bool> withCallers(const std::vector<bool>& marked) const;
  // The functions that compiled and whose callees, transitively, all compiled.
  std::vector<bool> analyzable() const;
  // Where each attribute is declared (the analysis's findings point there).
  std::vector<lang::Loc> attributePlaces() const;

  std::vector<std::string> roots_;
  const vm::BuiltinTable& builtins_;
  ChangeDetection detection_;
  std::vector<std::unique_ptr<Unit>> units_;  // index = Loc::file
  std::unordered_map<std::string, uint32_t> unitByPath_;
  TreeWatch watch_;
  TreeWatch::Changes changes_;
  std::unordered_map<std::string, std::string> overlays_;
  std::vector<std::string> overlaysEdited_;  // since the last refresh: re-read like files the watch named
  lang::SourceSet sources_;
  lang::Declarations decls_;
  lang::Diagnostics diags_;
  std::vector<std::shared_ptr<const vm::Function>> compiled_;
  // Per function, whom it calls: from its code, or from its call statements if it did not compile;
  // as written (the recursion check names cycles in that order), and as sets (sorted, each callee
  // once: what the analysis needs, a tenth of the edges where a function calls one sub-script often).
  std::vector<std::vector<uint32_t>> callGraph_, callSets_;
  // What the analysis saw when it last ran: which functions it could analyze, which were called
  // by some function (the others are roots), where the attributes were declared; and which
  // functions were recompiled since.
  std::vector<bool> analyzedOk_, analyzedCalled_, analysisStale_;
  std::vector<lang::Loc> analyzedPlaces_;
  bool analyzeEverything_ = true;  // after a full re-check, or a new analysis
  std::vector<lang::Diagnostics> compileDiags_;  // per function
  std::vector<lang::Diagnostics> analysisDiags_;  // per function
  lang::Diagnostics declDiags_, recursionDiags_;
  std::shared_ptr<const vm::Program> program_, lastGood_;
  bool ok_ = false, first_ = true;
  uint64_t declarationsGeneration_ = 0;
  std::unique_ptr<lang::Analysis> analysis_;
  RefreshStats stats_;
};

}  // namespace labseq
