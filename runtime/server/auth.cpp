#include "runtime/server/auth.hpp"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fcntl.h>
#include <sys/random.h>
#include <sys/stat.h>
#include <unistd.h>

namespace labseq::server {

std::string randomToken() {
  unsigned char bytes[32];
  std::size_t got = 0;
  while (got < sizeof bytes) {
    ssize_t n = ::getrandom(bytes + got, sizeof bytes - got, 0);
    if (n < 0) {
      if (errno == EINTR) continue;
      return {};
    }
    got += static_cast<std::size_t>(n);
  }
  static const char* hex = "0123456789abcdef";
  std::string out;
  for (unsigned char b : bytes) out += hex[b >> 4], out += hex[b & 15];
  return out;
}

bool loadOrCreateToken(const std::string& path, std::string& token, std::string& why, bool* created) {
  if (created) *created = false;
  int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC | O_NOFOLLOW, 0600);
  if (fd >= 0) {
    token = randomToken();
    if (token.empty()) {
      ::close(fd);
      ::unlink(path.c_str());
      why = "cannot generate a token: getrandom failed";
      return false;
    }
    std::string line = token + "\n";
    bool ok = ::write(fd, line.data(), line.size()) == static_cast<ssize_t>(line.size()) && ::fsync(fd) == 0;
    ::close(fd);
    if (!ok) {
      ::unlink(path.c_str());
      why = "cannot write the token file '" + path + "': " + std::strerror(errno);
      return false;
    }
    if (created) *created = true;
    return true;
  }
  // O_CREAT|O_EXCL does not follow a symbolic link: one planted there fails with EEXIST and is
  // refused below by O_NOFOLLOW.
  if (errno != EEXIST) {
    why = "cannot create the token file '" + path + "': " + std::strerror(errno);
    return false;
  }
  // O_NONBLOCK: a FIFO (or a device) planted in its place must not hang the start in open().
  fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NOFOLLOW | O_NONBLOCK | O_NOCTTY);
  if (fd < 0) {
    if (errno == ELOOP) why = "the token file '" + path + "' is a symbolic link; refused (give the real file's path)";
    else why = "cannot open the token file '" + path + "': " + std::strerror(errno);
    return false;
  }
  struct stat st {};
  if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
    ::close(fd);
    why = "the token file '" + path + "' is not a regular file";
    return false;
  }
  if ((st.st_mode & 077) != 0) {
    ::close(fd);
    char mode[8];
    std::snprintf(mode, sizeof mode, "%03o", static_cast<unsigned>(st.st_mode & 0777));
    why = "the token file '" + path + "' is readable or writable by others (mode " + mode +
          "); chmod 600 it or delete it to generate a new one";
    return false;
  }
  if (st.st_uid != ::geteuid()) {
    ::close(fd);
    why = "the token file '" + path + "' belongs to another user";
    return false;
  }
  char buf[256];
  ssize_t n = ::read(fd, buf, sizeof buf);
  ::close(fd);
  if (n <= 0) {
    why = "the token file '" + path + "' is empty";
    return false;
  }
  token.assign(buf, static_cast<std::size_t>(n));
  while (!token.empty() && (token.back() == '\n' || token.back() == '\r' || token.back() == ' ')) token.pop_back();
  if (token.size() < 32) {
    why = "the token in '" + path + "' is shorter than 32 characters";
    return false;
  }
  return true;
}

}  // namespace labseq::server
