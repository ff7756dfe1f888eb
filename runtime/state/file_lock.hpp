// The journal file's own descriptor, optionally with an exclusive advisory lock (flock) on it. The
// lock belongs to the inode, not to a name: a hard link or a symbolic link to the journal meets the
// same lock (a lock on "<path>.lock" would not), and no lock file is ever created. The kernel
// releases it when the process dies, SIGKILL included, so a crashed writer never leaves a stale lock.
#pragma once

#include <sys/types.h>

#include <filesystem>
#include <optional>
#include <string>
#include <utility>

#include "devices/common/result.hpp"

namespace labseq::state {

class FileLock {
 public:
  FileLock() = default;
  FileLock(FileLock&& o) noexcept : fd_(std::exchange(o.fd_, -1)), dev_(o.dev_), ino_(o.ino_) {}
  FileLock& operator=(FileLock&& o) noexcept;
  FileLock(const FileLock&) = delete;
  FileLock& operator=(const FileLock&) = delete;
  ~FileLock();

  // Opens the existing regular file `file` without following a symbolic link and without blocking
  // (a FIFO is refused, not waited on), and locks it without waiting: ErrorCode::InUse if another
  // holder exists. `what` starts every message.
  static Result<FileLock> acquire(const std::filesystem::path& file, const std::string& what);

  // Why `file` no longer names the locked inode (deleted, or replaced by another file), or nullopt.
  std::optional<std::string> moved(const std::filesystem::path& file) const;

 private:
  FileLock(int fd, dev_t dev, ino_t ino) : fd_(fd), dev_(dev), ino_(ino) {}
  int fd_ = -1;
  dev_t dev_ = 0;
  ino_t ino_ = 0;
};

}  // namespace labseq::state
