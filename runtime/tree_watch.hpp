#pragma once
// Tells the script database which of its files may have changed since it last asked, so that a
// refresh with nothing edited costs one read() instead of a stat() per file (Linux inotify).
//
// It only narrows the search: every file it names is still compared by stat and content hash. When
// it cannot vouch for a directory (no inotify, the watch limit reached, a network file system whose
// remote edits raise no events, an overflowed event queue, a directory created, removed or moved)
// it answers "rescan" and the database falls back to stat-ing everything.
#include <string>
#include <unordered_map>
#include <vector>

namespace labseq {

class TreeWatch {
 public:
  TreeWatch() = default;
  ~TreeWatch();
  TreeWatch(const TreeWatch&) = delete;
  TreeWatch& operator=(const TreeWatch&) = delete;

  // Drops every watch and starts afresh; false when inotify is not available (then watch() is false too).
  bool restart();
  // Watches a directory's entries. Call it before reading the directory, so that nothing that
  // changes after the listing goes unseen. False when this directory cannot be vouched for.
  bool watch(const std::string& dir);

  struct Changes {
    bool rescan = false;              // the structure may have changed, or events were lost
    std::vector<std::string> edited;  // paths of .seq files whose content or metadata changed
  };
  // Everything that happened since the last poll (or restart); never blocks.
  void poll(Changes& out);

 private:
  int fd_ = -1;
  std::unordered_map<int, std::string> dirByWatch_;
  std::vector<char> buffer_;
};

}  // namespace labseq
