#include "lang/source.hpp"

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

namespace labseq::lang {

SourceFile::SourceFile(std::string path, std::string text)
    : path_(std::move(path)), text_(std::move(text)), size_(text_.size()) {
  text_.push_back('\0');
}

std::string_view SourceFile::lineText(uint32_t line) const {
  if (lineStarts_.empty()) {
    lineStarts_.push_back(0);
    for (std::size_t i = 0; i < size_; ++i)
      if (text_[i] == '\n') lineStarts_.push_back(static_cast<uint32_t>(i + 1));
  }
  if (line == 0 || line > lineStarts_.size()) return {};
  std::size_t start = lineStarts_[line - 1];
  std::size_t stop = line < lineStarts_.size() ? lineStarts_[line] - 1 : size_;
  if (stop > start && text_[stop - 1] == '\r') --stop;
  return {text_.data() + start, stop - start};
}

std::unique_ptr<SourceFile> readSourceFile(const std::string& path, std::string& error) {
  // A single open() then read() loop: a file that vanishes or shrinks while read gives a
  // consistent (possibly short) text or an error, never a crash.
  constexpr std::size_t kMaxScriptBytes = 64u << 20;
  int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) {
    error = std::strerror(errno);
    return nullptr;
  }
  struct stat st {};
  if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
    error = S_ISDIR(st.st_mode) ? "is a directory" : "not a regular file";
    ::close(fd);
    return nullptr;
  }
  // Read straight into the text, sized from fstat (plus the lexer's NUL sentinel); a file that
  // grows meanwhile is read on in steps.
  std::string text;
  std::size_t used = 0;
  text.resize(static_cast<std::size_t>(std::max<off_t>(st.st_size, 0)) + 1);
  for (;;) {
    if (used == text.size()) text.resize(text.size() + 65536);
    ssize_t n = ::read(fd, text.data() + used, text.size() - used);
    if (n < 0) {
      if (errno == EINTR) continue;
      error = std::strerror(errno);
      ::close(fd);
      return nullptr;
    }
    if (n == 0) break;
    used += static_cast<std::size_t>(n);
    if (used > kMaxScriptBytes) {
      error = "larger than 64 MiB";
      ::close(fd);
      return nullptr;
    }
  }
  text.resize(used);  // keeps the capacity: the sentinel appended by SourceFile needs no copy
  ::close(fd);
  auto file = std::make_unique<SourceFile>(path, std::move(text));
  file->setModified(static_cast<int64_t>(st.st_mtim.tv_sec) * 1000000000 + st.st_mtim.tv_nsec);
  return file;
}

}  // namespace labseq::lang
