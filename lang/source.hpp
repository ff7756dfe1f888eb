#pragma once
// A source file held in memory for the whole life of its AST: names in the AST are views into it.
#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

namespace labseq::lang {

struct Loc {
  uint32_t file = 0;  // index into the SourceSet
  uint32_t line = 0;  // 1-based
  uint32_t col = 0;   // 1-based, in bytes
  uint32_t len = 1;   // length of the underlined span in bytes
};

class SourceFile {
 public:
  SourceFile(std::string path, std::string text);
  const std::string& path() const { return path_; }
  // The text is followed by a NUL sentinel that the lexer relies on.
  const char* begin() const { return text_.data(); }
  const char* end() const { return text_.data() + size_; }
  std::size_t size() const { return size_; }
  std::string_view text() const { return {text_.data(), size_}; }
  // The line `line` (1-based) without its newline; empty if out of range.
  std::string_view lineText(uint32_t line) const;
  // When the file was last modified (ns since the epoch; 0 if not read from disk): of two
  // definitions of one name, the newer is the one reported.
  int64_t modified() const { return modified_; }
  void setModified(int64_t ns) { modified_ = ns; }

 private:
  std::string path_;
  std::string text_;
  std::size_t size_;
  int64_t modified_ = 0;
  mutable std::vector<uint32_t> lineStarts_;  // built on first use (only diagnostics need it)
};

// Reads a whole file; on failure returns nullptr and sets `error` to the reason.
std::unique_ptr<SourceFile> readSourceFile(const std::string& path, std::string& error);

}  // namespace labseq::lang
