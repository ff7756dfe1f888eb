#pragma once
// Diagnostics: what every stage of the front end reports, and the three ways they are printed
// (text with the source line and a caret, JSON for editors, SARIF 2.1.0 for CI).
#include <cstdint>
#include <iosfwd>
#include <string>
#include <vector>

#include "lang/source.hpp"

namespace labseq::lang {

enum class Severity : uint8_t { Note, Warning, Error };

struct Diagnostic {
  Severity severity = Severity::Error;
  Loc loc;
  std::string code;     // stable identifier, e.g. "E-unknown-name"; documented in docs/diagnostics.md
  std::string message;
  std::vector<std::pair<Loc, std::string>> notes;  // "first defined here", trace of a state checker finding
};

class SourceSet;

// Every diagnostic is recorded, as GCC reports every error: a file yields at most a few a line,
// so memory stays proportional to the input. Printing may cap them (printDiagnostics).
class Diagnostics {
 public:
  void error(Loc loc, std::string code, std::string message);
  void warning(Loc loc, std::string code, std::string message);
  Diagnostic& add(Severity sev, Loc loc, std::string code, std::string message);

  const std::vector<Diagnostic>& all() const { return list_; }
  std::size_t errorCount() const { return errors_; }
  std::size_t warningCount() const { return warnings_; }
  bool hasErrors() const { return errors_ > 0; }
  void clear();
  void append(const Diagnostics& other);
  void sortByLocation();

 private:
  std::vector<Diagnostic> list_;
  std::size_t errors_ = 0, warnings_ = 0;
};

// All files of one run; Loc::file indexes into it.
class SourceSet {
 public:
  // `file` may be null for a file that could not be read; its path still names it.
  uint32_t add(const SourceFile* file, std::string path = {});
  const SourceFile* file(uint32_t index) const { return index < files_.size() ? files_[index] : nullptr; }
  const std::string& path(uint32_t index) const;
  std::size_t size() const { return files_.size(); }
  void clear() { files_.clear(); paths_.clear(); }

 private:
  std::vector<const SourceFile*> files_;
  std::vector<std::string> paths_;
};

enum class DiagnosticFormat { Text, Json, Sarif };

// maxErrors > 0 stops after that many errors (warnings in between are shown); what is left out
// is counted on a last line (text) or in "not_shown" (JSON, and the SARIF run's properties).
void printDiagnostics(std::ostream& out, const SourceSet& sources, const Diagnostics& diags,
                      DiagnosticFormat format, bool color = false, std::size_t maxErrors = 0);
// Bytes that are not printable UTF-8 are shown as \xNN so that any input echoes safely.
std::string printableLine(std::string_view line);
// Where the first byte that printableLine would escape is (npos: the line is printable UTF-8).
std::size_t firstUnprintable(std::string_view line);

}  // namespace labseq::lang
