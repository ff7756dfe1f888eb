#include "lang/diagnostics.hpp"

#include <algorithm>
#include <nlohmann/json.hpp>
#include <ostream>
#include <span>

namespace labseq::lang {

Diagnostic& Diagnostics::add(Severity sev, Loc loc, std::string code, std::string message) {
  // A message quotes tokens; a hostile megabyte token must not become a megabyte message.
  constexpr std::size_t kMaxMessage = 300;
  if (message.size() > kMaxMessage) {
    message.resize(kMaxMessage);
    message += "...";
  }
  if (sev == Severity::Error) ++errors_;
  if (sev == Severity::Warning) ++warnings_;
  list_.push_back({sev, loc, std::move(code), std::move(message), {}});
  return list_.back();
}

void Diagnostics::error(Loc loc, std::string code, std::string message) {
  add(Severity::Error, loc, std::move(code), std::move(message));
}

void Diagnostics::warning(Loc loc, std::string code, std::string message) {
  add(Severity::Warning, loc, std::move(code), std::move(message));
}

void Diagnostics::clear() {
  list_.clear();
  errors_ = warnings_ = 0;
}

void Diagnostics::append(const Diagnostics& other) {
  list_.insert(list_.end(), other.list_.begin(), other.list_.end());
  errors_ += other.errors_;
  warnings_ += other.warnings_;
}

void Diagnostics::sortByLocation() {
  std::stable_sort(list_.begin(), list_.end(), [](const Diagnostic& a, const Diagnostic& b) {
    if (a.loc.file != b.loc.file) return a.loc.file < b.loc.file;
    if (a.loc.line != b.loc.line) return a.loc.line < b.loc.line;
    return a.loc.col < b.loc.col;
  });
}

uint32_t SourceSet::add(const SourceFile* file, std::string path) {
  files_.push_back(file);
  paths_.push_back(file && path.empty() ? file->path() : std::move(path));
  return static_cast<uint32_t>(files_.size() - 1);
}

const std::string& SourceSet::path(uint32_t index) const {
  static const std::string unknown = "<input>";
  return index < paths_.size() && !paths_[index].empty() ? paths_[index] : unknown;
}

namespace {

// The length of the printable character at line[i]: 1 for a tab or printable ASCII, 2 to 4 for
// well-formed UTF-8 (Unicode's table 3-7: no overlong forms, no surrogates, nothing above
// U+10FFFF); 0 for a byte that is not one.
std::size_t printableAt(std::string_view line, std::size_t i) {
  const auto c = static_cast<unsigned char>(line[i]);
  if (c == '\t' || (c >= 0x20 && c < 0x7f)) return 1;
  const std::size_t n = c >= 0xc2 && c <= 0xdf ? 2 : c >= 0xe0 && c <= 0xef ? 3 : c >= 0xf0 && c <= 0xf4 ? 4 : 0;
  if (n == 0 || i + n > line.size()) return 0;
  const auto second = static_cast<unsigned char>(line[i + 1]);
  const unsigned char lo = c == 0xe0 ? 0xa0 : c == 0xf0 ? 0x90 : 0x80;
  const unsigned char hi = c == 0xed ? 0x9f : c == 0xf4 ? 0x8f : 0xbf;
  if (second < lo || second > hi) return 0;
  for (std::size_t k = 2; k < n; ++k)
    if ((static_cast<unsigned char>(line[i + k]) & 0xc0) != 0x80) return 0;
  return n;
}

}  // namespace

std::string printableLine(std::string_view line) {
  std::string out;
  out.reserve(line.size());
  static const char* hex = "0123456789abcdef";
  for (std::size_t i = 0; i < line.size();) {
    if (const std::size_t n = printableAt(line, i)) {
      out.append(line.substr(i, n));
      i += n;
    } else {
      const auto c = static_cast<unsigned char>(line[i++]);
      out += "\\x";
      out += hex[c >> 4];
      out += hex[c & 15];
    }
  }
  return out;
}

std::size_t firstUnprintable(std::string_view line) {
  for (std::size_t i = 0; i < line.size();) {
    const std::size_t n = printableAt(line, i);
    if (n == 0) return i;
    i += n;
  }
  return std::string_view::npos;
}

namespace {

const char* severityName(Severity s) {
  switch (s) {
    case Severity::Error: return "error";
    case Severity::Warning: return "warning";
    case Severity::Note: return "note";
  }
  return "error";
}

std::string pathOf(const SourceSet& sources, const Loc& loc) { return sources.path(loc.file); }

void printOneText(std::ostream& out, const SourceSet& sources, Severity sev, const Loc& loc,
                  const std::string& message, const std::string& code, bool color) {
  const char* bold = color ? "\033[1m" : "";
  const char* reset = color ? "\033[0m" : "";
  const char* hue = !color ? "" : sev == Severity::Error ? "\033[1;31m" : sev == Severity::Warning ? "\033[1;35m" : "\033[1;36m";
  out << bold << pathOf(sources, loc);
  if (loc.line) out << ':' << loc.line << ':' << loc.col;  // line 0: about the whole file
  out << ": " << reset << hue
      << severityName(sev) << ": " << reset << bold << printableLine(message) << reset;
  if (!code.empty()) out << " [" << code << ']';
  out << '\n';
  const SourceFile* f = sources.file(loc.file);
  if (!f || loc.line == 0) return;
  std::string_view raw = f->lineText(loc.line);
  constexpr std::size_t kMaxShown = 200;  // a huge line is shown around the caret only
  std::size_t from = 0;
  if (loc.col > kMaxShown) from = loc.col - kMaxShown / 2;
  std::string_view shown = raw.substr(std::min(from, raw.size()), kMaxShown);
  out << "  " << printableLine(shown) << '\n' << "  ";
  std::size_t caret = loc.col > from ? loc.col - 1 - from : 0;
  // One column a character: the continuation bytes of UTF-8 take none (well-formed text is shown
  // as is, see printableLine; other bytes are shown as \xNN and keep one column each, near enough).
  auto continuation = [](char c) { return (static_cast<unsigned char>(c) & 0xc0) == 0x80; };
  for (std::size_t i = 0; i < caret && i < shown.size(); ++i)
    if (!continuation(shown[i])) out << (shown[i] == '\t' ? '\t' : ' ');
  out << hue << '^';
  for (uint32_t i = 1; i < loc.len && i < 80; ++i)
    if (caret + i >= shown.size() || !continuation(shown[caret + i])) out << '~';
  out << reset << '\n';
}

nlohmann::json locJson(const SourceSet& sources, const Loc& loc) {
  return {{"file", pathOf(sources, loc)}, {"line", loc.line}, {"column", loc.col}, {"length", loc.len}};
}

// What a cap of maxErrors leaves out: the diagnostics from the first error past the cap on.
struct Shown {
  std::span<const Diagnostic> list;
  std::size_t errorsLeft = 0, warningsLeft = 0;
};

Shown shownPart(const Diagnostics& diags, std::size_t maxErrors) {
  const auto& all = diags.all();
  std::size_t n = 0, errors = 0;
  for (; n < all.size(); ++n)
    if (all[n].severity == Severity::Error && maxErrors && ++errors > maxErrors) break;
  Shown s{std::span<const Diagnostic>(all.data(), n)};
  for (std::size_t i = n; i < all.size(); ++i) {
    if (all[i].severity == Severity::Error) ++s.errorsLeft;
    if (all[i].severity == Severity::Warning) ++s.warningsLeft;
  }
  return s;
}

std::string plural(std::size_t n, const char* word) { return std::to_string(n) + " " + word + (n == 1 ? "" : "s"); }

nlohmann::json notShownJson(const Shown& s) { return {{"errors", s.errorsLeft}, {"warnings", s.warningsLeft}}; }

nlohmann::json sarif(const SourceSet& sources, const Shown& shown) {
  using nlohmann::json;
  json rules = json::array();
  std::vector<std::string> seen;
  json results = json::array();
  auto physical = [&](const Loc& loc) {
    return json{{"physicalLocation",
                 {{"artifactLocation", {{"uri", pathOf(sources, loc)}}},
                  {"region", {{"startLine", std::max<uint32_t>(loc.line, 1)}, {"startColumn", std::max<uint32_t>(loc.col, 1)},
                              {"endColumn", std::max<uint32_t>(loc.col, 1) + loc.len}}}}}};
  };
  for (const auto& d : shown.list) {
    if (std::find(seen.begin(), seen.end(), d.code) == seen.end()) {
      seen.push_back(d.code);
      rules.push_back({{"id", d.code}, {"helpUri", "docs/diagnostics.md#" + d.code}});
    }
    json related = json::array();
    int id = 0;
    for (const auto& [nloc, text] : d.notes) {
      json r = physical(nloc);
      r["id"] = id++;
      r["message"] = {{"text", printableLine(text)}};
      related.push_back(r);
    }
    json r = {{"ruleId", d.code},
              {"level", d.severity == Severity::Error ? "error" : d.severity == Severity::Warning ? "warning" : "note"},
              {"message", {{"text", printableLine(d.message)}}},
              {"locations", json::array({physical(d.loc)})}};
    if (!related.empty()) r["relatedLocations"] = related;
    results.push_back(r);
  }
  json run = {{"tool", {{"driver", {{"name", "labseq"}, {"informationUri", "docs/language.md"}, {"rules", rules}}}}},
              {"results", results}};
  if (shown.errorsLeft || shown.warningsLeft) run["properties"] = {{"not_shown", notShownJson(shown)}};
  return {{"$schema", "https://json.schemastore.org/sarif-2.1.0.json"}, {"version", "2.1.0"}, {"runs", json::array({run})}};
}

}  // namespace

void printDiagnostics(std::ostream& out, const SourceSet& sources, const Diagnostics& diags,
                      DiagnosticFormat format, bool color, std::size_t maxErrors) {
  const Shown shown = shownPart(diags, maxErrors);
  if (format == DiagnosticFormat::Text) {
    for (const auto& d : shown.list) {
      printOneText(out, sources, d.severity, d.loc, d.message, d.code, color);
      for (const auto& [loc, text] : d.notes) printOneText(out, sources, Severity::Note, loc, text, "", color);
    }
    if (shown.errorsLeft)
      out << plural(shown.errorsLeft, "more error") << (shown.warningsLeft ? " and " + plural(shown.warningsLeft, "warning") : "")
          << " not shown (--max-errors " << maxErrors << ")\n";
    return;
  }
  if (format == DiagnosticFormat::Sarif) {
    out << sarif(sources, shown).dump(2, ' ', false, nlohmann::json::error_handler_t::replace) << '\n';
    return;
  }
  nlohmann::json arr = nlohmann::json::array();
  for (const auto& d : shown.list) {
    nlohmann::json j = locJson(sources, d.loc);
    j["severity"] = severityName(d.severity);
    j["code"] = d.code;
    j["message"] = printableLine(d.message);
    nlohmann::json notes = nlohmann::json::array();
    for (const auto& [loc, text] : d.notes) {
      nlohmann::json n = locJson(sources, loc);
      n["message"] = printableLine(text);
      notes.push_back(n);
    }
    if (!notes.empty()) j["notes"] = notes;
    arr.push_back(j);
  }
  nlohmann::json doc{{"diagnostics", arr}, {"errors", diags.errorCount()}, {"warnings", diags.warningCount()}};
  if (shown.errorsLeft) doc["not_shown"] = notShownJson(shown);
  out << doc.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) << '\n';
}

}  // namespace labseq::lang
