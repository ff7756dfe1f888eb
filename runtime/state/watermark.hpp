// The durable watermark: the seq and hash of the last committed record, kept outside the SQLite
// files ("<journal>.watermark"), written after every commit and fdatasync'ed at each execution's end
// (see Journal::commit). The next open compares it with
// the journal: a journal that ends before it, or whose record at that seq differs, lost committed
// records (a damaged or deleted -wal, a truncated main file) and is refused instead of starting as
// if nothing happened. The file has two checksummed slots written in turn, so a torn write leaves
// the previous mark readable; the mark never runs ahead of the journal (it is written after COMMIT).
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <utility>

#include "devices/common/result.hpp"
#include "runtime/state/record.hpp"

namespace labseq::state {

struct Mark {
  Seq seq = 0;
  std::uint64_t hash = 0;  // recordHash of the record at `seq`
};

// A stable 64-bit hash of every stored field of a record (as Journal::commit stores it).
std::uint64_t recordHash(const Record& r);

class Watermark {
 public:
  Watermark() = default;
  Watermark(Watermark&& o) noexcept : fd_(std::exchange(o.fd_, -1)), next_(o.next_) {}
  Watermark& operator=(Watermark&& o) noexcept;
  Watermark(const Watermark&) = delete;
  Watermark& operator=(const Watermark&) = delete;
  ~Watermark();

  static std::filesystem::path pathFor(const std::filesystem::path& journal);
  // Opens the watermark file, never through a symlink. `create`: make it (0644) if missing. Errors:
  // NotFound (missing and not `create`), Io.
  static Result<Watermark> open(const std::filesystem::path& file, bool writable, bool create);

  // The newest valid slot; nullopt if none is valid (never written, or both slots damaged).
  Result<std::optional<Mark>> read();
  // Writes `m` over the older slot; `sync`: and fdatasyncs it (else it is in the page cache, which
  // a process crash does not lose).
  Result<void> write(Mark m, bool sync = true);

 private:
  explicit Watermark(int fd) : fd_(fd) {}
  int fd_ = -1;
  int next_ = 0;  // the slot the next write goes to (the older one)
};

}  // namespace labseq::state
