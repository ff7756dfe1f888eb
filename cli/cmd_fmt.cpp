// labseq fmt: rewrites .seq files in the canonical layout (lang/format.hpp, docs/fmt.md).
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "cli/commands.hpp"
#include "lang/diagnostics.hpp"
#include "lang/format.hpp"
#include "lang/source.hpp"

namespace labseq::cli {

namespace {

namespace fs = std::filesystem;

// The files named, a folder standing for its .seq files (recursively, in name order). A path
// that does not exist is reported and counts as an error.
std::vector<std::string> collect(const std::vector<std::string>& paths, bool& failed) {
  std::vector<std::string> files;
  for (const std::string& path : paths) {
    std::error_code ec;
    if (fs::is_directory(path, ec)) {
      std::vector<std::string> found;
      for (fs::recursive_directory_iterator it(path, ec), end; !ec && it != end; it.increment(ec))
        if (it->path().extension() == ".seq" && it->is_regular_file(ec)) found.push_back(it->path().string());
      if (ec) {
        std::cerr << path << ": error: cannot list the folder: " << ec.message() << '\n';
        failed = true;
      }
      std::sort(found.begin(), found.end());
      files.insert(files.end(), found.begin(), found.end());
    } else if (fs::exists(path, ec)) {
      files.push_back(path);
    } else {
      std::cerr << path << ": error: no such file or folder\n";
      failed = true;
    }
  }
  return files;
}

// Replaces `path` with `text` in one step (a temporary file beside it, then rename), keeping its
// permission bits: a crash leaves the old file or the new one, never half of one.
bool writeAtomically(const std::string& path, const std::string& text, std::string& error) {
  std::error_code ec;
  const fs::path target = fs::is_symlink(path, ec) ? fs::canonical(path, ec) : fs::path(path);  // rewrite what a link points to
  if (ec) {
    error = ec.message();
    return false;
  }
  struct stat st {};
  if (::stat(target.c_str(), &st) != 0) {
    error = std::strerror(errno);
    return false;
  }
  std::string temp = target.string() + ".fmt-XXXXXX";
  const int fd = ::mkstemp(temp.data());
  if (fd < 0) {
    error = std::string("cannot create a temporary file beside it: ") + std::strerror(errno);
    return false;
  }
  bool ok = ::fchmod(fd, st.st_mode & 07777) == 0;
  for (std::size_t done = 0; ok && done < text.size();) {
    const ssize_t n = ::write(fd, text.data() + done, text.size() - done);
    if (n < 0 && errno == EINTR) continue;
    ok = n > 0;
    if (ok) done += static_cast<std::size_t>(n);
  }
  ok = ok && ::fsync(fd) == 0;
  const int savedErrno = errno;
  ok = ::close(fd) == 0 && ok;
  if (ok && ::rename(temp.c_str(), target.c_str()) == 0) return true;
  error = std::strerror(ok ? errno : savedErrno);
  ::unlink(temp.c_str());
  return false;
}

// `--diff`: each line that would change, as "path:LINE", then "-old" and "+new". The layout never
// moves a line, so line i of the old text becomes line i of the new one (blank lines at the end
// of the file go: they have no new line).
void printDiff(const std::string& path, std::string_view before, std::string_view after) {
  auto next = [](std::string_view& text, bool& any) {
    any = !text.empty();
    const std::size_t end = std::min(text.find('\n'), text.size());
    std::string_view line = text.substr(0, end);
    text.remove_prefix(std::min(end + 1, text.size()));
    return line;
  };
  for (std::size_t line = 1;; ++line) {
    bool hasOld = false, hasNew = false;
    const std::string_view oldLine = next(before, hasOld), newLine = next(after, hasNew);
    if (!hasOld && !hasNew) break;
    if (hasOld == hasNew && oldLine == newLine) continue;
    std::cout << path << ':' << line << '\n';
    if (hasOld) std::cout << '-' << lang::printableLine(oldLine) << '\n';
    if (hasNew) std::cout << '+' << lang::printableLine(newLine) << '\n';
  }
}

}  // namespace

void addFmt(CLI::App& app, int& exitCode) {
  struct Options {
    std::vector<std::string> paths;
    bool check = false;
    bool diff = false;
  };
  auto opts = std::make_shared<Options>();
  CLI::App* sub = app.add_subcommand("fmt", "Rewrite .seq files in the canonical layout (docs/fmt.md)");
  sub->add_option("paths", opts->paths, "Files, or folders of .seq files")->required();
  sub->add_flag("--check", opts->check, "Change nothing: name the files that would change (exit 1 if any)");
  sub->add_flag("--diff", opts->diff, "As --check, and show each line that would change (-old, +new)");
  sub->footer("Exit status: 0 all files are (now) formatted, 1 --check found files to format, 2 a file could not be read, parsed or written.");
  sub->callback([opts, &exitCode] {
    opts->check = opts->check || opts->diff;
    bool failed = false;
    std::size_t changed = 0;
    const std::vector<std::string> files = collect(opts->paths, failed);
    for (const std::string& path : files) {
      std::string error;
      std::unique_ptr<lang::SourceFile> file = lang::readSourceFile(path, error);
      if (!file) {
        std::cerr << path << ": error: cannot read: " << error << '\n';
        failed = true;
        continue;
      }
      Result<std::string> formatted = lang::formatSource(file->text());
      if (!formatted) {
        std::cerr << path << ':' << formatted.error().message << '\n';
        failed = true;
        continue;
      }
      if (*formatted == file->text()) continue;
      ++changed;
      if (opts->diff) {
        printDiff(path, file->text(), *formatted);
      } else if (opts->check) {
        std::cout << path << '\n';
      } else if (!writeAtomically(path, *formatted, error)) {
        std::cerr << path << ": error: cannot write: " << error << '\n';
        failed = true;
      }
    }
    std::cerr << files.size() << " files, " << changed << (opts->check ? " would be reformatted" : " reformatted") << '\n';
    exitCode = failed ? 2 : opts->check && changed > 0 ? 1 : 0;
  });
}

}  // namespace labseq::cli
