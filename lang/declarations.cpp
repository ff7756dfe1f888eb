#include "lang/declarations.hpp"

#include <algorithm>
#include <cmath>

namespace labseq::lang {

namespace {

uint64_t mix(uint64_t h, std::string_view s) {
  for (unsigned char c : s) h = (h ^ c) * 1099511628211ull;
  return (h ^ 0xff) * 1099511628211ull;
}

uint64_t mixNumber(uint64_t h, double v) {
  uint64_t bits;
  static_assert(sizeof bits == sizeof v);
  __builtin_memcpy(&bits, &v, sizeof bits);
  for (int i = 0; i < 8; ++i) h = (h ^ ((bits >> (8 * i)) & 0xff)) * 1099511628211ull;
  return h;
}

std::string str(std::string_view s) { return std::string(s); }

}  // namespace

// Edit distance for "did you mean" hints; small inputs only.
namespace {

std::size_t distance(std::string_view a, std::string_view b) {
  if (a.size() > 40 || b.size() > 40) return 99;
  std::size_t d[41][41];
  for (std::size_t i = 0; i <= a.size(); ++i) d[i][0] = i;
  for (std::size_t j = 0; j <= b.size(); ++j) d[0][j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i)
    for (std::size_t j = 1; j <= b.size(); ++j)
      d[i][j] = std::min({d[i - 1][j] + 1, d[i][j - 1] + 1, d[i - 1][j - 1] + (a[i - 1] == b[j - 1] ? 0 : 1)});
  return d[a.size()][b.size()];
}

}  // namespace

std::string suggest(std::string_view name, const std::vector<std::string>& candidates) {
  std::string best;
  std::size_t bestD = name.size() <= 3 ? 1 : 2;
  for (const auto& c : candidates) {
    std::size_t dd = distance(name, c);
    if (dd <= bestD && (best.empty() || dd < bestD)) {
      best = c;
      bestD = dd;
    }
  }
  return best.empty() ? std::string() : " (did you mean '" + best + "'?)";
}

const char* symbolKindName(SymbolKind k) {
  switch (k) {
    case SymbolKind::Attribute: return "attribute";
    case SymbolKind::Color: return "color";
    case SymbolKind::Trsf: return "transform";
    case SymbolKind::Device: return "device";
    case SymbolKind::Function: return "function";
  }
  return "name";
}

bool quantityFits(const ast::Quantity& q, Dimension want) { return q.dim == want || q.plainZero; }

std::string withArticle(std::string_view noun) {
  bool vowel = !noun.empty() && std::string_view("aeiou").find(noun[0]) != std::string_view::npos;
  return (vowel ? "an " : "a ") + str(noun);
}

std::string quantityMismatch(const ast::Quantity& q, Dimension want, std::string_view what) {
  if (q.dim == Dimension::None)
    return "a plain number where " + str(what) + " (" + withArticle(dimensionName(want)) + ") is expected: write it with a unit";
  if (want == Dimension::None)
    return withArticle(dimensionName(q.dim)) + " where " + str(what) + " (a plain number) is expected";
  return withArticle(dimensionName(q.dim)) + " where " + str(what) + " (" + withArticle(dimensionName(want)) + ") is expected";
}

bool coordspecToIsometry(std::span<const ast::Quantity> q, Loc where, Eigen::Isometry3d& out, Diagnostics& diags) {
  if (q.size() != 6) {
    diags.error(q.empty() ? where : q.front().loc, "E-coordspec",
                "a coordspec has six values x y z rx ry rz, found " + std::to_string(q.size()));
    return false;
  }
  static const char* names[6] = {"x", "y", "z", "rx", "ry", "rz"};
  bool ok = true;
  for (int i = 0; i < 6; ++i) {
    Dimension want = i < 3 ? Dimension::Length : Dimension::Angle;
    if (!quantityFits(q[i], want)) {
      diags.error(q[i].loc, "E-unit", quantityMismatch(q[i], want, names[i]));
      ok = false;
    }
  }
  if (!ok) return false;
  out = Eigen::Isometry3d::Identity();
  out.translation() = Eigen::Vector3d(q[0].value, q[1].value, q[2].value);
  if (q[3].value == 0 && q[4].value == 0 && q[5].value == 0) return true;  // most coordspecs: no trigonometry
  out.linear() = (Eigen::AngleAxisd(q[5].value, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(q[4].value, Eigen::Vector3d::UnitY()) *
                  Eigen::AngleAxisd(q[3].value, Eigen::Vector3d::UnitX()))
                     .toRotationMatrix();
  return true;
}

bool paramKindFromName(std::string_view n, vm::ArgKind& kind) {
  using K = vm::ArgKind;
  static const std::pair<std::string_view, K> kinds[] = {
      {"trsf", K::Trsf}, {"device", K::Device}, {"color", K::Color}, {"length", K::Length}, {"angle", K::Angle},
      {"time", K::Time}, {"force", K::Force}, {"torque", K::Torque}, {"number", K::Number}};
  for (auto& [name, k] : kinds)
    if (name == n) {
      kind = k;
      return true;
    }
  return false;
}

const Symbol* Declarations::find(std::string_view name) const { return symbols_.find(name); }

bool Declarations::newer(const Loc& a, const Loc& b) const {
  int64_t ma = a.file < modified_.size() ? modified_[a.file] : 0, mb = b.file < modified_.size() ? modified_[b.file] : 0;
  if (ma != mb) return ma > mb;
  return a.file != b.file ? a.file > b.file : a.line > b.line;
}

std::optional<uint32_t> Declarations::define(std::string_view name, SymbolKind kind, uint32_t tableSize, Loc loc, Diagnostics& diags) {
  auto [first, inserted] = symbols_.insert(name, Symbol{kind, tableSize, loc, false});
  if (inserted) return tableSize;
  // Two definitions: the newer one is the mistake (a file added beside shipped ones) and is
  // reported, the older one is the note, and the name keeps meaning the older one.
  const bool keep = newer(loc, first->loc);
  const Loc error = keep ? loc : first->loc, note = keep ? first->loc : loc;
  const SymbolKind kept = keep ? first->kind : kind;
  auto& d = diags.add(Severity::Error, error, "E-duplicate", "'" + str(name) + "' is already defined as " + withArticle(symbolKindName(kept)));
  d.notes.push_back({note, "first defined here"});
  first->duplicated = true;
  if (keep) return std::nullopt;
  // This one is older: it takes the other's slot if they are of one kind (the other one is
  // dropped), or a slot of its own (the other one stays in its table, unnamed).
  uint32_t slot = kind == first->kind ? first->index : tableSize;
  *first = Symbol{kind, slot, loc, true};
  symbols_.rekey(name);  // the key views the text of the file that now defines it
  return slot;
}

void Declarations::addAttribute(const ast::AttributeDecl& d, Diagnostics& diags) {
  vm::Attribute attr;
  attr.name = str(d.name.text);
  attr.reasonability = d.reasonability;
  for (std::size_t i = 0; i < d.values.size(); ++i) {
    for (std::size_t j = 0; j < i; ++j)
      if (d.values[j].text == d.values[i].text) {
        auto& diag = diags.add(Severity::Error, d.values[i].loc, "E-domain",
                               "value '" + str(d.values[i].text) + "' appears twice in the domain of '" + attr.name + "'");
        diag.notes.push_back({d.values[j].loc, "first listed here"});
      }
    if (d.values[i].text == "unknown") {
      diags.error(d.values[i].loc, "E-domain", "'unknown' is reserved: every attribute can be unknown at run time");
    }
    attr.values.push_back(str(d.values[i].text));
  }
  if (d.values.size() > 63) {
    diags.error(d.name.loc, "E-domain", "an attribute has at most 63 values");
  }
  auto init = std::find(attr.values.begin(), attr.values.end(), d.initial.text);
  if (init == attr.values.end()) {
    diags.error(d.initial.loc, "E-domain",
                "initial value '" + str(d.initial.text) + "' is not in the domain of '" + attr.name + "'");
  } else {
    attr.initial = static_cast<uint16_t>(init - attr.values.begin());
  }
  // A declaration with errors is still entered, so that its uses don't cascade into more errors.
  if (auto slot = define(d.name.text, SymbolKind::Attribute, static_cast<uint32_t>(program_.attributes.size()), d.name.loc, diags))
    put(program_.attributes, *slot, std::move(attr));
}

void Declarations::addColor(const ast::ColorDecl& d, Diagnostics& diags) {
  if (d.keyword.text != "angle") {
    diags.error(d.keyword.loc, "E-syntax", "a color is declared as: color NAME angle 215deg");
  } else if (!quantityFits(d.angle, Dimension::Angle)) {
    diags.error(d.angle.loc, "E-unit", quantityMismatch(d.angle, Dimension::Angle, "the color's angle"));
  }
  if (auto slot = define(d.name.text, SymbolKind::Color, static_cast<uint32_t>(program_.colors.size()), d.name.loc, diags))
    put(program_.colors, *slot, vm::Color{str(d.name.text), d.angle.value});
}

void Declarations::addTrsf(const ast::TrsfDecl& d, Diagnostics& diags) {
  Eigen::Isometry3d pose;
  if (!coordspecToIsometry(d.coords, d.name.loc, pose, diags)) pose.setIdentity();
  if (auto slot = define(d.name.text, SymbolKind::Trsf, static_cast<uint32_t>(program_.globalTrsfNames.size()), d.name.loc, diags)) {
    put(program_.globalTrsfNames, *slot, str(d.name.text));
    put(program_.globalTrsfInit, *slot, pose);
  }
}

namespace {

// What the lab reads from a property line, checked before it does: a quantity of the key's
// dimension, or one of its words.
void checkDeviceValue(const vm::DeviceKey& spec, const ast::Statement& line, Diagnostics& diags) {
  const std::string key = str(spec.name);
  if (spec.quantity) {
    const char* dim = dimensionName(spec.dim);
    if (line.args.empty() || line.args[0].type != ast::ArgType::Quantity) {
      diags.error(line.args.empty() ? line.command.loc : line.args[0].loc, "E-device", key + " takes " + withArticle(dim));
    } else if (!quantityFits(line.args[0].quantity(), spec.dim)) {
      diags.error(line.args[0].loc, "E-unit", quantityMismatch(line.args[0].quantity(), spec.dim, "the " + key));
    }
    return;
  }
  if (spec.words.empty()) return;
  std::string known;
  for (auto& w : spec.words) known += (known.empty() ? "" : ", ") + w;
  if (line.args.empty() || !line.args[0].isPlainName()) {
    diags.error(line.args.empty() ? line.command.loc : line.args[0].loc, "E-device", key + " takes one of: " + known);
    return;
  }
  std::string_view word = line.args[0].plainName().text;
  if (std::find(spec.words.begin(), spec.words.end(), word) == spec.words.end())
    diags.error(line.args[0].loc, "E-device", "unknown device " + key + " '" + str(word) + "' (known: " + known + ")" + suggest(word, spec.words));
}

}  // namespace

void Declarations::addDevice(const ast::DeviceDecl& d, const SourceFile& src, const vm::BuiltinTable& builtins, Diagnostics& diags) {
  vm::Device dev;
  dev.name = str(d.name.text);
  auto quantities = [&](const ast::Statement& s, std::size_t from, std::vector<ast::Quantity>& out) {
    for (std::size_t i = from; i < s.args.size(); ++i) {
      if (s.args[i].type != ast::ArgType::Quantity) {
        diags.error(s.args[i].loc, "E-device", "expected a number with a unit");
        return false;
      }
      out.push_back(s.args[i].quantity());
    }
    return true;
  };
  std::vector<std::string_view> seenKeys;
  for (const auto& line : d.lines) {
    std::string_view key = line.command.text;
    if (key == "station") {
      std::vector<ast::Quantity> q;
      if (!quantities(line, 0, q) || q.size() != 3) {
        if (q.size() != 3) diags.error(line.command.loc, "E-device", "station takes x y phi, e.g. station 4.20m 1.35m 90deg");
        continue;
      }
      static const Dimension dims[3] = {Dimension::Length, Dimension::Length, Dimension::Angle};
      static const char* what[3] = {"the station's x", "the station's y", "the station's heading"};
      for (int i = 0; i < 3; ++i) {
        if (!quantityFits(q[i], dims[i])) {
          diags.error(q[i].loc, "E-unit", quantityMismatch(q[i], dims[i], what[i]));
        }
        dev.station[i] = q[i].value;
      }
      dev.hasStation = true;
    } else if (key == "base") {
      std::vector<ast::Quantity> q;
      if (quantities(line, 0, q)) coordspecToIsometry(q, line.command.loc, dev.frame, diags);
    } else if (key == "frame") {
      if (line.args.empty() || !line.args[0].isPlainName()) {
        diags.error(line.command.loc, "E-device", "a frame is declared as: frame NAME x y z rx ry rz");
        continue;
      }
      std::vector<ast::Quantity> q;
      Eigen::Isometry3d pose;
      if (!quantities(line, 1, q) || !coordspecToIsometry(q, line.args[0].loc, pose, diags)) {
        continue;
      }
      std::string fname = str(line.args[0].plainName().text);
      for (auto& f : dev.frames)
        if (f.name == fname) {
          diags.error(line.args[0].loc, "E-duplicate", "frame '" + fname + "' is defined twice in device '" + dev.name + "'");
        }
      dev.frames.push_back({fname, pose});
    } else {
      const vm::DeviceKey* spec = builtins.deviceKey(key);
      if (!spec) {
        auto& keys = builtins.deviceKeys();
        std::string known = "station, base, frame";
        for (auto& k : keys) known += ", " + k;
        // `end` is a candidate for `End`: a keyword written with a capital is a property to the parser.
        std::vector<std::string> candidates{"station", "base", "frame", "end"};
        candidates.insert(candidates.end(), keys.begin(), keys.end());
        diags.error(line.command.loc, "E-device", "unknown device property '" + str(key) + "' (known: " + known + ")" + suggest(key, candidates));
        continue;
      }
      checkDeviceValue(*spec, line, diags);
      // The rest of the line, as written, for the lab engine that owns this key.
      std::string_view text = src.lineText(line.command.loc.line);
      std::size_t at = line.command.loc.col - 1 + key.size();
      std::string rest = at < text.size() ? str(text.substr(at)) : std::string();
      if (auto hash = rest.find('#'); hash != std::string::npos) rest.resize(hash);
      while (!rest.empty() && (rest.back() == ' ' || rest.back() == '\t' || rest.back() == '\\')) rest.pop_back();
      std::size_t lead = rest.find_first_not_of(" \t");
      dev.properties.push_back({str(key), lead == std::string::npos ? std::string() : rest.substr(lead)});
    }
    seenKeys.push_back(key);
  }
  if (auto slot = define(d.name.text, SymbolKind::Device, static_cast<uint32_t>(program_.devices.size()), d.name.loc, diags))
    put(program_.devices, *slot, std::move(dev));
}

void Declarations::addFunction(const ast::FunctionDecl& d, uint32_t fileIndex, const std::string& file, Diagnostics& diags) {
  FunctionSignature sig{&d, static_cast<uint32_t>(functions_.size()), fileIndex, file, {}, true};
  for (std::size_t i = 0; i < d.params.size(); ++i) {
    const auto& p = d.params[i];
    vm::ArgKind kind;
    if (!paramKindFromName(p.kind.text, kind)) {
      diags.error(p.kind.loc, "E-param",
                  "unknown parameter kind '" + str(p.kind.text) + "' (known: trsf device color length angle time force torque number)");
      sig.paramsOk = false;
      kind = vm::ArgKind::Number;
    }
    for (std::size_t j = 0; j < i; ++j)
      if (d.params[j].name.text == p.name.text) {
        diags.error(p.name.loc, "E-duplicate", "parameter '" + str(p.name.text) + "' appears twice");
        sig.paramsOk = false;
      }
    if (const Symbol* s = find(p.name.text); s && s->kind != SymbolKind::Function) {
      // Checked again after all declarations are in: see Declarations::build.
    }
    sig.params.push_back({str(p.name.text), kind});
  }
  if (d.params.size() > 16) {
    diags.error(d.name.loc, "E-param", "a function takes at most 16 parameters");
    sig.paramsOk = false;
  }
  if (auto slot = define(d.name.text, SymbolKind::Function, static_cast<uint32_t>(functions_.size()), d.name.loc, diags)) {
    sig.index = *slot;
    put(functions_, *slot, std::move(sig));
  }
}

std::vector<std::vector<uint32_t>> Declarations::callGraph() const {
  std::vector<std::vector<uint32_t>> graph(functions_.size());
  for (uint32_t i = 0; i < functions_.size(); ++i) graph[i] = calleesOf(i);
  return graph;
}

std::vector<uint32_t> Declarations::calleesOf(uint32_t function) const {
  std::vector<uint32_t> callees;
  for (const auto& st : functions_[function].decl->body) {
    std::size_t at = st.command.text == "call" ? 0 : st.command.text == "callif" ? 4 : SIZE_MAX;
    if (at == SIZE_MAX || at >= st.args.size() || !st.args[at].isPlainName()) continue;
    const Symbol* s = find(st.args[at].plainName().text);
    if (s && s->kind == SymbolKind::Function) callees.push_back(s->index);
  }
  return callees;
}

void Declarations::collectRestrictions(const std::vector<ParsedFile>& files, Diagnostics* diags) {
  restrictions_.assign(functions_.size(), {});
  for (const auto& f : files)
    for (const auto& r : f.tree->restrictions) {
      const Symbol* s = find(r.command.text);
      if (!s || s->kind != SymbolKind::Function) {
        if (diags) diags->error(r.command.loc, "E-unknown-function", "restrict names an unknown function '" + str(r.command.text) + "'");
        continue;
      }
      restrictions_[s->index].push_back(&r);
    }
}

void Declarations::rebind(const std::vector<ParsedFile>& files, uint32_t fileIndex, const ast::File& tree) {
  // This file's symbol keys view its old text (still alive while we are called): re-key them to
  // the new text, and take the new places.
  auto rekey = [&](const ast::Name& n) {
    Symbol* sym = symbols_.find(n.text);
    if (!sym || sym->loc.file != fileIndex) return;  // a duplicate: the symbol is another file's
    symbols_.rekey(n.text);
    sym->loc = n.loc;
  };
  for (const auto& d : tree.attributes) rekey(d.name);
  for (const auto& d : tree.colors) rekey(d.name);
  for (const auto& d : tree.trsfs) rekey(d.name);
  for (const auto& d : tree.devices) rekey(d.name);
  for (const auto& d : tree.functions) rekey(d.name);
  std::size_t k = 0;
  for (auto& sig : functions_)
    if (sig.fileIndex == fileIndex && k < tree.functions.size()) sig.decl = &tree.functions[k++];
  collectRestrictions(files, nullptr);
}

uint64_t declarationFingerprint(const ast::File& f) {
  uint64_t h = 1469598103934665603ull;
  auto name = [&](const ast::Name& n) { h = mix(h, n.text); };
  auto qty = [&](const ast::Quantity& q) { h = mixNumber(h, q.value); h = mixNumber(h, static_cast<double>(q.dim)); };
  auto args = [&](const ast::Statement& st) {
    name(st.command);
    for (const auto& a : st.args) {
      h = mixNumber(h, static_cast<double>(a.type));
      if (a.type == ast::ArgType::Quantity) qty(a.quantity());
      if (a.type == ast::ArgType::Name) name(a.plainName());
      for (const auto& fa : a.factors()) name(fa.name), name(fa.member);
      if (a.type == ast::ArgType::Assign) name(a.assign().key), name(a.assign().valueName), qty(a.assign().valueQty);
      for (const auto& item : a.clauseItems()) name(item.key), qty(item.valueQty);
      h = mix(h, a.text);
    }
  };
  for (const auto& d : f.attributes) {
    name(d.name), name(d.initial);
    for (const auto& v : d.values) name(v);
    h = mix(h, d.reasonability ? "r" : "-");
  }
  for (const auto& d : f.colors) name(d.name), name(d.keyword), qty(d.angle);
  for (const auto& d : f.trsfs) {
    name(d.name);
    for (const auto& q : d.coords) qty(q);
  }
  for (const auto& d : f.devices) {
    name(d.name);
    for (const auto& line : d.lines) args(line);
  }
  for (const auto& d : f.functions) {
    name(d.name);
    for (const auto& p : d.params) name(p.name), name(p.kind);
  }
  for (const auto& r : f.restrictions) args(r);
  return h;
}

void Declarations::build(const std::vector<ParsedFile>& files, const vm::BuiltinTable& builtins, Diagnostics& diags) {
  symbols_.clear();
  functions_.clear();
  program_ = vm::Program{};
  modified_.clear();
  for (const auto& f : files) {
    if (f.fileIndex >= modified_.size()) modified_.resize(f.fileIndex + 1, 0);
    modified_[f.fileIndex] = f.source->modified();
  }
  for (const auto& f : files) {
    for (const auto& d : f.tree->attributes) addAttribute(d, diags);
    for (const auto& d : f.tree->colors) addColor(d, diags);
    for (const auto& d : f.tree->trsfs) addTrsf(d, diags);
    for (const auto& d : f.tree->devices) addDevice(d, *f.source, builtins, diags);
    for (const auto& d : f.tree->functions) addFunction(d, f.fileIndex, f.source->path(), diags);
  }
  collectRestrictions(files, &diags);
  // A parameter must not hide a database name: a technician reading `move lid` must know what lid is.
  for (const auto& sig : functions_)
    for (const auto& p : sig.decl->params)
      if (const Symbol* s = find(p.name.text)) {
        auto& d = diags.add(Severity::Error, p.name.loc, "E-shadow",
                            "parameter '" + str(p.name.text) + "' hides the " + symbolKindName(s->kind) + " of that name");
        d.notes.push_back({s->loc, "defined here"});
      }
  for (const auto& b : builtins.all()) {
    program_.builtinNames.push_back(b.signature.name);
    program_.builtinFlags.push_back(b.signature.flags);
    program_.builtinSignatures.push_back(vm::signatureText(b.signature));
  }
}

}  // namespace labseq::lang
