#include "runtime/state/file_lock.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

namespace labseq::state {

FileLock& FileLock::operator=(FileLock&& o) noexcept {
  if (this != &o) {
    if (fd_ >= 0) ::close(fd_);
    fd_ = std::exchange(o.fd_, -1);
    dev_ = o.dev_;
    ino_ = o.ino_;
  }
  return *this;
}

FileLock::~FileLock() {
  if (fd_ >= 0) ::close(fd_);
}

Result<FileLock> FileLock::acquire(const std::filesystem::path& file, const std::string& what) {
  const int fd = ::open(file.c_str(), O_RDONLY | O_NOFOLLOW | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) {
    const int err = errno;
    if (err == ELOOP) return Error{ErrorCode::Io, what + ": " + file.string() + " turned into a symbolic link: refused"};
    return Error{ErrorCode::Io, what + ": cannot open " + file.string() + ": " + std::strerror(err)};
  }
  struct stat st {};
  if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
    ::close(fd);
    return Error{ErrorCode::Io, what + ": is not a regular file"};
  }
  if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
    const int err = errno;
    ::close(fd);
    if (err == EWOULDBLOCK)
      return Error{ErrorCode::InUse, what + ": is in use by another writer (the file " + file.string() +
                                         " is locked, under this or another name)"};
    return Error{ErrorCode::Io, what + ": cannot lock " + file.string() + ": " + std::strerror(err)};
  }
  return FileLock(fd, st.st_dev, st.st_ino);
}

std::optional<std::string> FileLock::moved(const std::filesystem::path& file) const {
  struct stat mine {}, named {};
  if (::fstat(fd_, &mine) != 0) return std::string("cannot stat the open journal: ") + std::strerror(errno);
  const bool hasName = ::lstat(file.c_str(), &named) == 0;
  if (hasName && (named.st_dev != dev_ || named.st_ino != ino_)) return "was replaced by another file while in use";
  if (mine.st_nlink == 0) return "was deleted while in use";
  if (!hasName) return "was renamed or moved while in use (" + file.string() + ": " + std::strerror(errno) + ")";
  return std::nullopt;
}

}  // namespace labseq::state
