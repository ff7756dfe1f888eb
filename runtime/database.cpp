#include "runtime/database.hpp"

#include <algorithm>
#include <dirent.h>
#include <set>
#include <sys/stat.h>

#include "lang/compiler.hpp"
#include "lang/parse.hpp"

namespace labseq {

struct Database::Unit {
  std::string path;
  struct stat st {};
  uint64_t hash = 0;
  uint64_t declPrint = 0, oldDeclPrint = 0;
  bool present = false, changed = false;
  bool watched = false;  // edits arrive as events; otherwise it is stat-ed at every refresh
  std::unique_ptr<lang::SourceFile> source;
  std::unique_ptr<lang::ast::File> tree;
  // The previous version stays alive through one refresh: the declarations view into it until rebound.
  std::unique_ptr<lang::SourceFile> oldSource;
  std::unique_ptr<lang::ast::File> oldTree;
  lang::Diagnostics parseDiags;
};

namespace {

struct Found {
  std::string path;
  bool watched;  // the directory watch reports its edits
};

uint64_t contentHash(std::string_view s) {
  // FNV-1a over 8-byte words: a change detector, not a cryptographic hash.
  uint64_t h = 1469598103934665603ull ^ s.size();
  std::size_t i = 0;
  for (; i + 8 <= s.size(); i += 8) {
    uint64_t w;
    __builtin_memcpy(&w, s.data() + i, 8);
    h = (h ^ w) * 1099511628211ull;
    h ^= h >> 29;
  }
  for (; i < s.size(); ++i) h = (h ^ static_cast<unsigned char>(s[i])) * 1099511628211ull;
  return h;
}

// The functions called, sorted, each once.
std::vector<uint32_t> calleeSet(std::vector<uint32_t> callees) {
  std::sort(callees.begin(), callees.end());
  callees.erase(std::unique(callees.begin(), callees.end()), callees.end());
  return callees;
}

bool samePlaces(const std::vector<lang::Loc>& a, const std::vector<lang::Loc>& b) {
  return std::equal(a.begin(), a.end(), b.begin(), b.end(), [](const lang::Loc& x, const lang::Loc& y) {
    return x.file == y.file && x.line == y.line && x.col == y.col && x.len == y.len;
  });
}

bool sameStat(const struct stat& a, const struct stat& b) {
  return a.st_ino == b.st_ino && a.st_size == b.st_size && a.st_mtim.tv_sec == b.st_mtim.tv_sec &&
         a.st_mtim.tv_nsec == b.st_mtim.tv_nsec && a.st_ctim.tv_nsec == b.st_ctim.tv_nsec;
}

// Visits each directory once (by device and inode), so a symbolic link loop is entered once. Each
// directory is watched before it is listed; a file reached through a symbolic link is not covered
// by its directory's watch (its target lives elsewhere), nor is one in a directory the watch refused.
void walk(const std::string& dir, std::vector<Found>& out, std::set<std::pair<dev_t, ino_t>>& seen, TreeWatch& watch, int depth) {
  struct stat self {};
  if (depth > 16 || ::stat(dir.c_str(), &self) != 0 || !seen.insert({self.st_dev, self.st_ino}).second) return;
  bool watched = watch.watch(dir);
  DIR* d = ::opendir(dir.c_str());
  if (!d) return;
  while (dirent* e = ::readdir(d)) {
    std::string_view name = e->d_name;
    if (name.empty() || name[0] == '.') continue;
    std::string path = dir + "/" + std::string(name);
    unsigned char type = e->d_type;
    bool link = type == DT_LNK;
    if (type == DT_UNKNOWN || type == DT_LNK) {
      struct stat st {};
      if (::stat(path.c_str(), &st) != 0) continue;
      type = S_ISDIR(st.st_mode) ? DT_DIR : S_ISREG(st.st_mode) ? DT_REG : DT_UNKNOWN;
    }
    if (type == DT_DIR) walk(path, out, seen, watch, depth + 1);
    else if (type == DT_REG && name.size() > 4 && name.substr(name.size() - 4) == ".seq") out.push_back({std::move(path), watched && !link});
  }
  ::closedir(d);
}

// Every .seq file under the roots, in path order; the watch (restarted by the caller) covers what it can.
void scan(const std::vector<std::string>& roots, TreeWatch& watch, std::vector<Found>& found) {
  for (const auto& root : roots) {
    struct stat st {};
    if (::stat(root.c_str(), &st) == 0 && S_ISDIR(st.st_mode)) {
      std::string r = root;
      while (r.size() > 1 && r.back() == '/') r.pop_back();
      std::set<std::pair<dev_t, ino_t>> seen;
      walk(r, found, seen, watch, 0);
    } else {
      found.push_back({root, false});  // a file given by name; reading it reports if it is missing
    }
  }
  std::sort(found.begin(), found.end(), [](const Found& a, const Found& b) { return a.path < b.path; });
  found.erase(std::unique(found.begin(), found.end(), [](const Found& a, const Found& b) { return a.path == b.path; }), found.end());
}

}  // namespace

Database::Database(std::vector<std::string> roots, const vm::BuiltinTable& builtins, ChangeDetection detection)
    : roots_(std::move(roots)), builtins_(builtins), detection_(detection) {}
Database::~Database() = default;

bool Database::reload(Unit& u, bool trustStat) {
  const std::string& path = u.path;
  struct stat st {};
  bool statOk = ::stat(path.c_str(), &st) == 0;
  auto overlay = overlays_.find(path);
  if (trustStat && u.source && statOk && sameStat(st, u.st) && overlay == overlays_.end()) return false;
  std::string why;
  auto source = overlay != overlays_.end() ? std::make_unique<lang::SourceFile>(path, overlay->second) : lang::readSourceFile(path, why);
  if (!source) {
    u.oldSource = std::move(u.source);
    u.oldTree = std::move(u.tree);
    u.tree = std::make_unique<lang::ast::File>();
    u.parseDiags.clear();
    u.parseDiags.error(lang::Loc{0, 0, 0, 0}, "E-io", "cannot read the file: " + why);
    u.hash = 0;
    u.st = {};
    return true;
  }
  uint64_t h = contentHash(source->text());
  u.st = st;
  if (u.source && h == u.hash) return false;  // touched but not changed
  u.hash = h;
  u.oldSource = std::move(u.source);
  u.source = std::move(source);
  return true;
}

// Re-reads one file if its stat or content changed; true when that needs a full recheck (a
// declaration changed, or the file cannot be read). A file the watch named is hashed whatever its
// stat says: an edit within one timestamp tick of the last read keeps size and times.
bool Database::update(uint32_t fileIndex, bool named) {
  Unit& u = *units_[fileIndex];
  ++stats_.filesStatted;
  if (!reload(u, !named)) return false;
  u.changed = true;
  ++stats_.filesReparsed;
  if (u.source) {
    u.parseDiags.clear();
    u.oldTree = std::move(u.tree);
    u.tree = std::make_unique<lang::ast::File>(lang::parseFile(*u.source, fileIndex, u.parseDiags));
  } else {
    for (auto& d : const_cast<std::vector<lang::Diagnostic>&>(u.parseDiags.all())) d.loc.file = fileIndex;
  }
  u.oldDeclPrint = u.declPrint;
  u.declPrint = lang::declarationFingerprint(*u.tree);
  return u.declPrint != u.oldDeclPrint || !u.source;
}

// Lists the directories again and stats every file; true when the set of files changed.
bool Database::rescan() {
  std::vector<Found> found;
  // Without a watch (not asked for, or inotify unavailable) every refresh rescans.
  if (detection_ == ChangeDetection::Watch) watch_.restart();
  scan(roots_, watch_, found);
  stats_.filesSeen = found.size();
  bool full = false;
  for (auto& u : units_) u->present = false;
  for (auto& f : found) {
    auto [it, added] = unitByPath_.emplace(f.path, static_cast<uint32_t>(units_.size()));
    if (added) {
      units_.push_back(std::make_unique<Unit>());
      units_.back()->path = f.path;
      full = true;
    }
    Unit& u = *units_[it->second];
    if (!u.present && !u.tree && !added) full = true;  // a file that comes back
    u.present = true;
    u.watched = f.watched;
    if (update(it->second, false)) full = true;
  }
  for (auto& u : units_)
    if (!u->present && u->tree) {
      u->oldTree = std::move(u->tree);
      u->oldSource = std::move(u->source);
      u->parseDiags.clear();
      full = true;
    }
  return full;
}

// Between rescans: the files the watch named, and those it cannot vouch for; true as update().
bool Database::updateEdited() {
  bool full = false;
  std::vector<uint32_t> named;
  for (const auto& path : changes_.edited) {
    auto it = unitByPath_.find(path);
    if (it == unitByPath_.end() || !units_[it->second]->present) return rescan();  // not a file we listed
    named.push_back(it->second);
  }
  for (const auto& path : overlaysEdited_) {
    auto it = unitByPath_.find(path);
    if (it != unitByPath_.end() && units_[it->second]->present) named.push_back(it->second);
  }
  stats_.fromEvents = true;
  std::sort(named.begin(), named.end());
  named.erase(std::unique(named.begin(), named.end()), named.end());
  for (uint32_t i : named)
    if (update(i, true)) full = true;
  for (uint32_t i = 0; i < units_.size(); ++i) {
    if (!units_[i]->present) continue;
    ++stats_.filesSeen;
    if (!units_[i]->watched && update(i, false)) full = true;
  }
  return full;
}

void Database::setOverlay(const std::string& path, std::string text) {
  overlays_[path] = std::move(text);
  overlaysEdited_.push_back(path);
}

void Database::clearOverlay(const std::string& path) {
  if (overlays_.erase(path)) overlaysEdited_.push_back(path);
}

bool Database::refresh() {
  stats_ = {};
  for (auto& u : units_) u->changed = false;
  watch_.poll(changes_);
  bool full = first_;

  if (first_ || changes_.rescan) {
    if (rescan()) full = true;
  } else if (updateEdited()) {
    full = true;
  }
  overlaysEdited_.clear();  // a rescan reads every overlay anyway
  bool anyChange = full || std::any_of(units_.begin(), units_.end(), [](auto& u) { return u->changed; });
  stats_.changed = anyChange;
  if (!anyChange) return ok_;
  // Declaration errors carry places that an edit may have moved: they are only kept by a full check.
  if (declDiags_.all().size()) full = true;

  sources_.clear();
  std::vector<lang::ParsedFile> files;
  for (uint32_t i = 0; i < units_.size(); ++i) {
    sources_.add(units_[i]->present ? units_[i]->source.get() : nullptr, units_[i]->path);
    if (units_[i]->present && units_[i]->tree && units_[i]->source) files.push_back({units_[i]->source.get(), i, units_[i]->tree.get()});
  }
  if (full) {
    declDiags_.clear();
    decls_.build(files, builtins_, declDiags_);
    ++declarationsGeneration_;
  } else {
    for (uint32_t i = 0; i < units_.size(); ++i)
      if (units_[i]->changed) decls_.rebind(files, i, *units_[i]->tree);
  }
  for (auto& u : units_) u->oldTree.reset(), u->oldSource.reset();

  vm::Program& prog = decls_.program();
  const auto& sigs = decls_.functions();
  stats_.fullRecheck = full;
  if (full) {
    compiled_.assign(sigs.size(), nullptr);
    callGraph_.assign(sigs.size(), {});
    callSets_.assign(sigs.size(), {});
    analysisStale_.assign(sigs.size(), true);
    analyzeEverything_ = true;
    compileDiags_.assign(sigs.size(), {});
    analysisDiags_.assign(sigs.size(), {});
  }
  // Calls compared as sets with the function's last ones, so that an edit that breaks a function
  // (its calls then read from its statements) and the one that repairs it cost no more than any
  // other edit of its body.
  bool callsChanged = full;
  for (std::size_t i = 0; i < sigs.size(); ++i) {
    if (!full && !units_[sigs[i].fileIndex]->changed) continue;
    compileDiags_[i].clear();
    compiled_[i] = lang::compileFunction(sigs[i], decls_, prog, builtins_, compileDiags_[i]);
    analysisStale_[i] = true;
    ++stats_.functionsCompiled;
    callGraph_[i] = compiled_[i] ? compiled_[i]->callees : decls_.calleesOf(static_cast<uint32_t>(i));
    std::vector<uint32_t> set = calleeSet(callGraph_[i]);
    if (set != callSets_[i]) callsChanged = true;
    callSets_[i] = std::move(set);
  }
  prog.functions.assign(compiled_.begin(), compiled_.end());
  diags_.clear();
  for (auto& u : units_)
    if (u->present) diags_.append(u->parseDiags);
  diags_.append(declDiags_);
  for (auto& d : compileDiags_) diags_.append(d);
  // Recursion can only appear where calls changed: a check that found none stays true while they
  // stay as they were (one that found some runs again, its places may have moved).
  if (callsChanged || !recursionDiags_.all().empty()) {
    recursionDiags_.clear();
    lang::checkCallGraph(decls_, callGraph_, recursionDiags_);
  }
  diags_.append(recursionDiags_);
  if (analysis_) {
    reanalyze();
    for (auto& d : analysisDiags_) diags_.append(d);
  }
  diags_.sortByLocation();
  first_ = false;
  ok_ = !diags_.hasErrors();
  auto snapshot = std::make_shared<vm::Program>(prog);
  program_ = snapshot;
  if (ok_) lastGood_ = snapshot;
  return ok_;
}

std::vector<bool> Database::analyzable() const {
  // A compiled function's row of callSets_ is its code's callees.
  // 0 = not yet known, 1 = being visited (a cycle, reported by the recursion check), 2 = yes, 3 = no.
  std::vector<uint8_t> state(compiled_.size(), 0);
  std::vector<std::pair<uint32_t, std::size_t>> stack;
  for (uint32_t root = 0; root < compiled_.size(); ++root) {
    if (state[root]) continue;
    stack.push_back({root, 0});
    state[root] = compiled_[root] ? 1 : 3;
    while (!stack.empty()) {
      auto& [fn, next] = stack.back();
      if (state[fn] == 1 && next < callSets_[fn].size()) {
        uint32_t c = callSets_[fn][next++];
        if (state[c] == 0) {
          state[c] = compiled_[c] ? 1 : 3;
          stack.push_back({c, 0});
        } else if (state[c] != 2) {
          state[fn] = 3;
        }
        continue;
      }
      uint8_t done = state[fn] == 1 ? 2 : 3;
      state[fn] = done;
      stack.pop_back();
      if (!stack.empty() && done == 3) state[stack.back().first] = 3;
    }
  }
  std::vector<bool> out(compiled_.size());
  for (std::size_t i = 0; i < out.size(); ++i) out[i] = state[i] == 2;
  return out;
}

std::vector<bool> Database::withCallers(const std::vector<bool>& marked) const {
  // The callers of each function, in one array: callers of f at [first[f], first[f + 1]).
  const std::size_t n = callSets_.size();
  std::vector<uint32_t> first(n + 1, 0), callers;
  for (const auto& callees : callSets_)
    for (uint32_t c : callees) ++first[c + 1];
  for (std::size_t f = 0; f < n; ++f) first[f + 1] += first[f];
  callers.resize(first[n]);
  std::vector<uint32_t> fill(first.begin(), first.end() - 1);
  for (uint32_t f = 0; f < n; ++f)
    for (uint32_t c : callSets_[f]) callers[fill[c]++] = f;
  std::vector<bool> out = marked;
  std::vector<uint32_t> work;
  for (uint32_t f = 0; f < n; ++f)
    if (out[f]) work.push_back(f);
  while (!work.empty()) {
    uint32_t f = work.back();
    work.pop_back();
    for (uint32_t k = first[f]; k < first[f + 1]; ++k)
      if (!out[callers[k]]) out[callers[k]] = true, work.push_back(callers[k]);
  }
  return out;
}

std::vector<lang::Loc> Database::attributePlaces() const {
  std::vector<lang::Loc> places;
  for (const auto& a : decls_.program().attributes) {
    const lang::Symbol* sym = decls_.find(a.name);
    places.push_back(sym ? sym->loc : lang::Loc{});
  }
  return places;
}

// A function's findings depend on whether it can be analyzed at all (it and everything it calls
// compiled: otherwise it has none), on whether some function calls it (a root is checked from the
// initial state, a sub-script only where it is called), on the code it runs, its own and its
// callees', transitively, and on the declarations (a full re-check) and where the attributes are
// declared (a finding's note points there). The functions whose inputs are as they were when the
// analysis last ran keep their findings, so that an edit beside errors costs no more than one in a
// clean program.
void Database::reanalyze() {
  const std::size_t n = compiled_.size();
  std::vector<bool> ok = analyzable(), called(n, false);
  for (const auto& callees : callSets_)
    for (uint32_t c : callees) called[c] = true;
  std::vector<lang::Loc> places = attributePlaces();
  const bool everything = analyzeEverything_ || analyzedOk_.size() != n || !samePlaces(places, analyzedPlaces_);
  const std::vector<bool> affected = everything ? std::vector<bool>(n, true) : withCallers(analysisStale_);
  analysis_->prepare(decls_.program(), decls_, callSets_);
  for (uint32_t i = 0; i < n; ++i) {
    if (!everything && ok[i] == analyzedOk_[i] && (!ok[i] || (!affected[i] && called[i] == analyzedCalled_[i]))) continue;
    analysisDiags_[i].clear();
    if (!ok[i]) continue;
    analysis_->analyze(i, analysisDiags_[i]);
    ++stats_.functionsAnalyzed;
  }
  analyzedOk_ = std::move(ok);
  analyzedCalled_ = std::move(called);
  analyzedPlaces_ = std::move(places);
  analysisStale_.assign(n, false);
  analyzeEverything_ = false;
}

}  // namespace labseq
