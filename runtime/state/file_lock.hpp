// An exclusive advisory lock (flock) on a file, held while the object lives. The kernel releases
// it when the process dies, SIGKILL included, so a crashed writer never leaves a stale lock.
#pragma once

#include <filesystem>
#include <optional>
#include <utility>

#include "devices/common/result.hpp"

namespace labseq::state {

class FileLock {
 public:
  FileLock() = default;
  FileLock(FileLock&& o) noexcept : fd_(std::exchange(o.fd_, -1)) {}
  FileLock& operator=(FileLock&& o) noexcept;
  FileLock(const FileLock&) = delete;
  FileLock& operator=(const FileLock&) = delete;
  ~FileLock();

  // Creates `path` if needed and locks it without waiting; ErrorCode::InUse if another holder exists.
  static Result<FileLock> acquire(const std::filesystem::path& path, const std::string& what);

 private:
  explicit FileLock(int fd) : fd_(fd) {}
  int fd_ = -1;
};

}  // namespace labseq::state
