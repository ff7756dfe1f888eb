#include "runtime/tree_watch.hpp"

#include <cerrno>
#include <cstring>
#include <sys/inotify.h>
#include <sys/vfs.h>
#include <unistd.h>

namespace labseq {

namespace {

// File systems whose remote edits raise no inotify event on this machine (statfs f_type values,
// as in linux/magic.h; CIFS/SMB2 and some others are missing from older headers).
bool remoteFileSystem(const std::string& dir) {
  struct statfs fs {};
  if (::statfs(dir.c_str(), &fs) != 0) return true;
  switch (static_cast<unsigned long>(fs.f_type)) {
    case 0x6969:      // NFS
    case 0x517B:      // SMB
    case 0xFF534D42:  // CIFS
    case 0xFE534D42:  // SMB2
    case 0x65735546:  // FUSE (sshfs and the like)
    case 0x01021997:  // 9P
    case 0x00C36400:  // Ceph
    case 0x5346414F:  // AFS
    case 0x73757245:  // Coda
      return true;
    default:
      return false;
  }
}

bool isSeqName(const char* name, std::size_t length) {
  return length > 4 && name[length - 4] == '.' && name[length - 3] == 's' && name[length - 2] == 'e' && name[length - 1] == 'q';
}

constexpr uint32_t kMask = IN_MODIFY | IN_CLOSE_WRITE | IN_ATTRIB | IN_CREATE | IN_DELETE | IN_MOVED_FROM | IN_MOVED_TO |
                           IN_DELETE_SELF | IN_MOVE_SELF | IN_ONLYDIR;
// Events that change which files exist, or that mean a watched directory is gone.
constexpr uint32_t kStructural = IN_CREATE | IN_DELETE | IN_MOVED_FROM | IN_MOVED_TO | IN_DELETE_SELF | IN_MOVE_SELF |
                                 IN_IGNORED | IN_UNMOUNT | IN_Q_OVERFLOW;

}  // namespace

TreeWatch::~TreeWatch() {
  if (fd_ >= 0) ::close(fd_);
}

bool TreeWatch::restart() {
  if (fd_ >= 0) ::close(fd_);
  dirByWatch_.clear();
  fd_ = ::inotify_init1(IN_NONBLOCK | IN_CLOEXEC);
  if (fd_ >= 0 && buffer_.empty()) buffer_.resize(64 * 1024);
  return fd_ >= 0;
}

bool TreeWatch::watch(const std::string& dir) {
  if (fd_ < 0 || remoteFileSystem(dir)) return false;
  int wd = ::inotify_add_watch(fd_, dir.c_str(), kMask);
  if (wd < 0) return false;  // ENOSPC: the user's watch limit; the directory is stat-scanned instead
  // One inode reached by two paths gets one watch: its events could not say which path they mean.
  auto [it, added] = dirByWatch_.emplace(wd, dir);
  return added || it->second == dir;
}

void TreeWatch::poll(Changes& out) {
  out.rescan = fd_ < 0;
  out.edited.clear();
  if (fd_ < 0) return;
  for (;;) {
    ssize_t n = ::read(fd_, buffer_.data(), buffer_.size());
    if (n < 0 && errno == EINTR) continue;
    if (n < 0 && errno == EAGAIN) return;
    if (n <= 0) {  // a broken descriptor: trust nothing from now on
      out.rescan = true;
      return;
    }
    for (ssize_t at = 0; at < n;) {
      inotify_event event;
      __builtin_memcpy(&event, buffer_.data() + at, sizeof event);
      const char* name = buffer_.data() + at + sizeof event;
      at += static_cast<ssize_t>(sizeof event + event.len);
      std::size_t length = event.len ? ::strnlen(name, event.len) : 0;
      if (event.mask & kStructural) {
        // A new, removed or renamed entry matters only if it is a directory or a script.
        if ((event.mask & IN_ISDIR) || isSeqName(name, length) || length == 0) out.rescan = true;
        continue;
      }
      if ((event.mask & IN_ISDIR) || !isSeqName(name, length)) continue;  // a directory's attributes, an editor's swap file
      auto dir = dirByWatch_.find(event.wd);
      if (dir == dirByWatch_.end()) {
        out.rescan = true;
        continue;
      }
      out.edited.push_back(dir->second + "/" + std::string(name, length));
    }
  }
}

}  // namespace labseq
