#include "runtime/database.hpp"

#include <algorithm>
#include <dirent.h>
#include <sys/stat.h>

#include "lang/compiler.hpp"
#include "lang/parse.hpp"

namespace labseq {

struct Database::Unit {
  std::string path;
  struct stat st {};
  uint64_t hash = 0;
  bool present = false, changed = false;
  std::unique_ptr<lang::SourceFile> source;
  std::unique_ptr<lang::ast::File> tree;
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

void walk(const std::string& dir, std::vector<std::string>& out, int depth) {
  if (depth > 16) return;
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
    if (type == DT_DIR) walk(path, out, depth + 1);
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
      walk(r, paths, 0);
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
    u.source.reset();
    u.tree = std::make_unique<lang::ast::File>();
    u.parseDiags.clear();
    u.parseDiags.error(lang::Loc{0, 0, 0, 0}, "E-io", "cannot read '" + path + "': " + why);
    u.hash = 0;
    u.st = {};
    return true;
  }
  uint64_t h = contentHash(source->text());
  u.st = st;
  if (u.source && h == u.hash) return false;  // touched but not changed
  u.hash = h;
  u.source = std::move(source);
  return true;
}

bool Database::refresh() {
  stats_ = {};
  std::vector<std::string> paths;
  scan(paths);
  stats_.filesSeen = paths.size();
  bool structureChanged = first_;
  for (auto& u : units_) u->present = false, u->changed = false;
  for (const auto& path : paths) {
    auto it = std::find_if(units_.begin(), units_.end(), [&](auto& u) { return u->path == path; });
    if (it == units_.end()) {
      units_.push_back(std::make_unique<Unit>());
      units_.back()->path = path;
      it = units_.end() - 1;
      structureChanged = true;
    }
    Unit& u = **it;
    u.present = true;
    uint32_t fileIndex = static_cast<uint32_t>(it - units_.begin());
    if (reload(u, path)) {
      u.changed = true;
      ++stats_.filesReparsed;
      if (u.source) {
        u.parseDiags.clear();
        u.tree = std::make_unique<lang::ast::File>(lang::parseFile(*u.source, fileIndex, u.parseDiags));
      } else {
        for (auto& d : const_cast<std::vector<lang::Diagnostic>&>(u.parseDiags.all())) d.loc.file = fileIndex;
      }
    }
  }
  for (auto& u : units_)
    if (!u->present && u->tree) {
      u->tree.reset();
      u->source.reset();
      u->parseDiags.clear();
      structureChanged = true;
    }
  bool anyChange = structureChanged || std::any_of(units_.begin(), units_.end(), [](auto& u) { return u->changed; });
  stats_.changed = anyChange;
  if (!anyChange) return ok_;

  sources_.clear();
  std::vector<lang::ParsedFile> files;
  for (uint32_t i = 0; i < units_.size(); ++i) {
    sources_.add(units_[i]->present ? units_[i]->source.get() : nullptr);
    if (units_[i]->present && units_[i]->tree && units_[i]->source) files.push_back({units_[i]->source.get(), i, units_[i]->tree.get()});
  }
  lang::Diagnostics declDiags;
  decls_.build(files, builtins_, declDiags);
  vm::Program& prog = decls_.program();
  const auto& sigs = decls_.functions();
  bool full = structureChanged || decls_.fingerprint() != lastFingerprint_ || compiled_.size() != sigs.size();
  stats_.fullRecheck = full;
  if (full) {
    compiled_.assign(sigs.size(), nullptr);
    compileDiags_.assign(sigs.size(), {});
  }
  for (std::size_t i = 0; i < sigs.size(); ++i) {
    bool fromChanged = false;
    if (!full)
      for (auto& u : units_)
        if (u->changed && u->source && u->source->path() == sigs[i].file) fromChanged = true;
    if (!full && !fromChanged) continue;
    compileDiags_[i].clear();
    compiled_[i] = lang::compileFunction(sigs[i], decls_, prog, builtins_, compileDiags_[i]);
    ++stats_.functionsCompiled;
  }
  prog.functions.assign(compiled_.begin(), compiled_.end());
  diags_.clear();
  for (auto& u : units_)
    if (u->present) diags_.append(u->parseDiags);
  diags_.append(declDiags);
  for (auto& d : compileDiags_) diags_.append(d);
  bool allCompiled = std::all_of(compiled_.begin(), compiled_.end(), [](auto& f) { return f != nullptr; });
  lang::checkCallGraph(decls_, diags_);
  if (allCompiled && !diags_.hasErrors() && analysis_) analysis_(prog, decls_, diags_);
  diags_.sortByLocation();
  lastFingerprint_ = decls_.fingerprint();
  first_ = false;
  ok_ = !diags_.hasErrors();
  auto snapshot = std::make_shared<vm::Program>(prog);
  program_ = snapshot;
  if (ok_) lastGood_ = snapshot;
  return ok_;
}

}  // namespace labseq
