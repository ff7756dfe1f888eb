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
  std::unique_ptr<lang::SourceFile> source;
  std::unique_ptr<lang::ast::File> tree;
  // The previous version stays alive through one refresh: the declarations view into it until rebound.
  std::unique_ptr<lang::SourceFile> oldSource;
  std::unique_ptr<lang::ast::File> oldTree;
  lang::Diagnostics parseDiags;
};

namespace {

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

bool sameStat(const struct stat& a, const struct stat& b) {
  return a.st_ino == b.st_ino && a.st_size == b.st_size && a.st_mtim.tv_sec == b.st_mtim.tv_sec &&
         a.st_mtim.tv_nsec == b.st_mtim.tv_nsec && a.st_ctim.tv_nsec == b.st_ctim.tv_nsec;
}

// Visits each directory once (by device and inode), so a symbolic link loop is entered once.
void walk(const std::string& dir, std::vector<std::string>& out, std::set<std::pair<dev_t, ino_t>>& seen, int depth) {
  struct stat self {};
  if (depth > 16 || ::stat(dir.c_str(), &self) != 0 || !seen.insert({self.st_dev, self.st_ino}).second) return;
  DIR* d = ::opendir(dir.c_str());
  if (!d) return;
  while (dirent* e = ::readdir(d)) {
    std::string_view name = e->d_name;
    if (name.empty() || name[0] == '.') continue;
    std::string path = dir + "/" + std::string(name);
    unsigned char type = e->d_type;
    if (type == DT_UNKNOWN || type == DT_LNK) {
      struct stat st {};
      if (::stat(path.c_str(), &st) != 0) continue;
      type = S_ISDIR(st.st_mode) ? DT_DIR : S_ISREG(st.st_mode) ? DT_REG : DT_UNKNOWN;
    }
    if (type == DT_DIR) walk(path, out, seen, depth + 1);
    else if (type == DT_REG && name.size() > 4 && name.substr(name.size() - 4) == ".seq") out.push_back(std::move(path));
  }
  ::closedir(d);
}

}  // namespace

Database::Database(std::vector<std::string> roots, const vm::BuiltinTable& builtins) : roots_(std::move(roots)), builtins_(builtins) {}
Database::~Database() = default;

void Database::scan(std::vector<std::string>& paths) const {
  for (const auto& root : roots_) {
    struct stat st {};
    if (::stat(root.c_str(), &st) == 0 && S_ISDIR(st.st_mode)) {
      std::string r = root;
      while (r.size() > 1 && r.back() == '/') r.pop_back();
      std::set<std::pair<dev_t, ino_t>> seen;
      walk(r, paths, seen, 0);
    } else {
      paths.push_back(root);  // a file given by name; reading it reports if it is missing
    }
  }
  std::sort(paths.begin(), paths.end());
  paths.erase(std::unique(paths.begin(), paths.end()), paths.end());
}

bool Database::reload(Unit& u, const std::string& path) {
  struct stat st {};
  bool statOk = ::stat(path.c_str(), &st) == 0;
  if (u.source && statOk && sameStat(st, u.st)) return false;
  std::string why;
  auto source = lang::readSourceFile(path, why);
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

bool Database::refresh() {
  stats_ = {};
  std::vector<std::string> paths;
  scan(paths);
  stats_.filesSeen = paths.size();
  bool full = first_;
  for (auto& u : units_) u->present = false, u->changed = false;
  for (const auto& path : paths) {
    auto [it, added] = unitByPath_.emplace(path, static_cast<uint32_t>(units_.size()));
    if (added) {
      units_.push_back(std::make_unique<Unit>());
      units_.back()->path = path;
      full = true;
    }
    uint32_t fileIndex = it->second;
    Unit& u = *units_[fileIndex];
    if (!u.present && !u.tree && !added) full = true;  // a file that comes back
    u.present = true;
    if (!reload(u, path)) continue;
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
    if (u.declPrint != u.oldDeclPrint || !u.source) full = true;
  }
  for (auto& u : units_)
    if (!u->present && u->tree) {
      u->oldTree = std::move(u->tree);
      u->oldSource = std::move(u->source);
      u->parseDiags.clear();
      full = true;
    }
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
  } else {
    for (uint32_t i = 0; i < units_.size(); ++i)
      if (units_[i]->changed) decls_.rebind(files, i, *units_[i]->tree);
  }
  for (auto& u : units_) u->oldTree.reset(), u->oldSource.reset();

  vm::Program& prog = decls_.program();
  const auto& sigs = decls_.functions();
  stats_.fullRecheck = full;
  std::vector<std::shared_ptr<const vm::Function>> previous;
  if (full) {
    compiled_.assign(sigs.size(), nullptr);
    compileDiags_.assign(sigs.size(), {});
    analysisDiags_.assign(sigs.size(), {});
  } else {
    previous = compiled_;
  }
  std::vector<bool> recompiled(sigs.size(), false);
  bool callsOrRulesChanged = full;
  for (std::size_t i = 0; i < sigs.size(); ++i) {
    if (!full && !units_[sigs[i].fileIndex]->changed) continue;
    compileDiags_[i].clear();
    compiled_[i] = lang::compileFunction(sigs[i], decls_, prog, builtins_, compileDiags_[i]);
    recompiled[i] = true;
    ++stats_.functionsCompiled;
    if (!full) {
      const auto& before = previous[i];
      const auto& after = compiled_[i];
      if (!before || !after || before->callees != after->callees || before->hasRule != after->hasRule ||
          before->rule.requires_ != after->rule.requires_ || before->rule.changes != after->rule.changes)
        callsOrRulesChanged = true;
    }
  }
  prog.functions.assign(compiled_.begin(), compiled_.end());
  diags_.clear();
  for (auto& u : units_)
    if (u->present) diags_.append(u->parseDiags);
  diags_.append(declDiags_);
  for (auto& d : compileDiags_) diags_.append(d);
  bool allCompiled = std::all_of(compiled_.begin(), compiled_.end(), [](auto& f) { return f != nullptr; });
  // Recursion can only appear where calls changed.
  if (callsOrRulesChanged || !allCompiled) {
    recursionDiags_.clear();
    std::vector<std::vector<uint32_t>> graph;
    if (allCompiled)
      for (const auto& f : compiled_) graph.push_back(f->callees);
    else
      graph = decls_.callGraph();
    lang::checkCallGraph(decls_, graph, recursionDiags_);
  }
  diags_.append(recursionDiags_);
  if (allCompiled && !diags_.hasErrors() && analysis_) {
    analysis_->prepare(prog, decls_);
    std::vector<bool> redo = toReanalyze(recompiled, callsOrRulesChanged || previousAnalysisIncomplete_);
    for (uint32_t i = 0; i < sigs.size(); ++i)
      if (redo[i]) {
        analysisDiags_[i].clear();
        analysis_->analyze(i, analysisDiags_[i]);
      }
    for (auto& d : analysisDiags_) diags_.append(d);
    previousAnalysisIncomplete_ = false;
  } else {
    previousAnalysisIncomplete_ = true;
  }
  diags_.sortByLocation();
  first_ = false;
  ok_ = !diags_.hasErrors();
  auto snapshot = std::make_shared<vm::Program>(prog);
  program_ = snapshot;
  if (ok_) lastGood_ = snapshot;
  return ok_;
}

std::vector<bool> Database::toReanalyze(const std::vector<bool>& recompiled, bool everything) const {
  const auto& fns = decls_.program().functions;
  std::vector<bool> redo(fns.size(), everything);
  if (everything) return redo;
  // A function's findings depend on the code it runs: its own and its callees', transitively.
  std::vector<std::vector<uint32_t>> callers(fns.size());
  for (uint32_t i = 0; i < fns.size(); ++i)
    for (uint32_t c : fns[i]->callees) callers[c].push_back(i);
  std::vector<uint32_t> work;
  for (uint32_t i = 0; i < fns.size(); ++i)
    if (recompiled[i]) redo[i] = true, work.push_back(i);
  while (!work.empty()) {
    uint32_t f = work.back();
    work.pop_back();
    for (uint32_t c : callers[f])
      if (!redo[c]) redo[c] = true, work.push_back(c);
  }
  return redo;
}

}  // namespace labseq
