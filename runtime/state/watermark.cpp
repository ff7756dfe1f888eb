#include "runtime/state/watermark.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <cstring>

namespace labseq::state {
namespace {

constexpr std::uint32_t kMagic = 0x4D57424C;  // "LBWM"
constexpr std::uint32_t kVersion = 1;
constexpr std::size_t kSlotSize = 32;  // magic, version, seq, hash, checksum: well inside one sector

struct Fnv {
  std::uint64_t h = 0xcbf29ce484222325ULL;
  void bytes(const void* p, std::size_t n) {
    for (std::size_t i = 0; i < n; ++i) h = (h ^ static_cast<const unsigned char*>(p)[i]) * 0x100000001b3ULL;
  }
  void integer(std::int64_t v) { bytes(&v, sizeof v); }
  // Length-prefixed, with NULL distinct from "".
  void text(const std::optional<std::string>& s) {
    integer(s ? static_cast<std::int64_t>(s->size()) : -1);
    if (s) bytes(s->data(), s->size());
  }
  void text(const std::string& s) { text(s.empty() ? std::nullopt : std::optional<std::string>(s)); }
};

Error markError(const std::string& what, const std::filesystem::path& file) {
  return Error{ErrorCode::Io, "watermark " + file.string() + ": " + what + ": " + std::strerror(errno)};
}

std::array<unsigned char, kSlotSize> encode(Mark m) {
  std::array<unsigned char, kSlotSize> b{};
  std::memcpy(b.data(), &kMagic, 4);
  std::memcpy(b.data() + 4, &kVersion, 4);
  std::memcpy(b.data() + 8, &m.seq, 8);
  std::memcpy(b.data() + 16, &m.hash, 8);
  Fnv f;
  f.bytes(b.data(), 24);
  std::memcpy(b.data() + 24, &f.h, 8);
  return b;
}

std::optional<Mark> decode(const unsigned char* b) {
  std::uint32_t magic = 0, version = 0;
  std::uint64_t check = 0;
  std::memcpy(&magic, b, 4);
  std::memcpy(&version, b + 4, 4);
  std::memcpy(&check, b + 24, 8);
  Fnv f;
  f.bytes(b, 24);
  if (magic != kMagic || version != kVersion || check != f.h) return std::nullopt;
  Mark m;
  std::memcpy(&m.seq, b + 8, 8);
  std::memcpy(&m.hash, b + 16, 8);
  return m;
}

}  // namespace

// Mirrors how Journal::commit binds a record: empty text and a zero invocation are NULL, and only
// change/override rows store old and new values.
std::uint64_t recordHash(const Record& r) {
  Fnv f;
  f.integer(r.seq);
  f.integer(r.timeNs);
  f.text(std::string(to_string(r.kind)));
  f.integer(r.invocation);
  for (const std::string* s : {&r.function, &r.arguments, &r.required, &r.changes}) f.text(*s);
  f.text(r.outcome ? std::string(to_string(*r.outcome)) : std::string());
  f.text(r.attribute);
  const bool hasValues = r.kind == RecordKind::Change || r.kind == RecordKind::Override;
  f.text(hasValues ? r.oldValue : std::nullopt);
  f.text(hasValues ? r.newValue : std::nullopt);
  for (const std::string* s : {&r.who, &r.message, &r.key, &r.value}) f.text(*s);
  return f.h;
}

Watermark& Watermark::operator=(Watermark&& o) noexcept {
  if (this != &o) {
    if (fd_ >= 0) ::close(fd_);
    fd_ = std::exchange(o.fd_, -1);
    next_ = o.next_;
  }
  return *this;
}

Watermark::~Watermark() {
  if (fd_ >= 0) ::close(fd_);
}

std::filesystem::path Watermark::pathFor(const std::filesystem::path& journal) {
  return journal.string() + ".watermark";
}

Result<Watermark> Watermark::open(const std::filesystem::path& file, bool writable, bool create) {
  // O_NONBLOCK: a FIFO planted here must not hang the open; it is refused below.
  int flags = (writable ? O_RDWR : O_RDONLY) | O_NOFOLLOW | O_CLOEXEC | O_NONBLOCK;
  if (create) flags |= O_CREAT;
  const int fd = ::open(file.c_str(), flags, 0644);
  if (fd < 0) {
    if (errno == ENOENT) return Error{ErrorCode::NotFound, "watermark " + file.string() + " is missing"};
    if (errno == ELOOP) return Error{ErrorCode::Io, "watermark " + file.string() + " is a symbolic link: refused"};
    return markError("cannot open", file);
  }
  struct stat st {};
  if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
    ::close(fd);
    return Error{ErrorCode::Io, "watermark " + file.string() + " is not a regular file"};
  }
  return Watermark(fd);
}

Result<std::optional<Mark>> Watermark::read() {
  std::array<unsigned char, 2 * kSlotSize> b{};
  const ssize_t n = ::pread(fd_, b.data(), b.size(), 0);
  if (n < 0) return Error{ErrorCode::Io, std::string("watermark: cannot read: ") + std::strerror(errno)};
  std::optional<Mark> best;
  for (int slot = 0; slot < 2; ++slot) {
    if (n < static_cast<ssize_t>((slot + 1) * kSlotSize)) break;
    auto m = decode(b.data() + slot * kSlotSize);
    if (m && (!best || m->seq > best->seq)) {
      best = m;
      next_ = 1 - slot;  // overwrite the other, older slot next
    }
  }
  return best;
}

Result<void> Watermark::write(Mark m, bool sync) {
  const auto b = encode(m);
  if (::pwrite(fd_, b.data(), b.size(), static_cast<off_t>(next_ * kSlotSize)) != static_cast<ssize_t>(b.size()) ||
      (sync && ::fdatasync(fd_) != 0))
    return Error{ErrorCode::Io, std::string("watermark: cannot write: ") + std::strerror(errno ? errno : ENOSPC)};
  next_ = 1 - next_;
  return {};
}

}  // namespace labseq::state
