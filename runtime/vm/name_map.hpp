#pragma once
// A small open-addressing hash map from names to values, for the lookups the compiler makes a few
// times on every statement (symbols, builtins). std::unordered_map costs a node allocation per
// entry, a murmur hash and a modulo by a prime per lookup; this costs a word-at-a-time hash of
// the name and, nearly always, one probe in a power-of-two table.
//
// Key is std::string (the map owns its names) or std::string_view (the caller keeps the text
// alive and may re-point a key at an equal text elsewhere with rekey()). No erase: tables are
// rebuilt, never shrunk, which keeps probing simple (no tombstones).
#include <cstdint>
#include <cstring>
#include <string_view>
#include <utility>
#include <vector>

namespace labseq::vm {

// Eight bytes at a time, each folded in by a multiply; the last (or only) word is read with
// overlapping fixed-size loads rather than a variable-length copy, so a short name costs one or
// two steps and no call.
inline uint64_t hashName(std::string_view s) {
  constexpr uint64_t k = 0x9E3779B97F4A7C15ull;
  auto load64 = [](const char* p) { uint64_t w; std::memcpy(&w, p, 8); return w; };
  auto load32 = [](const char* p) { uint32_t w; std::memcpy(&w, p, 4); return static_cast<uint64_t>(w); };
  const char* p = s.data();
  std::size_t n = s.size();
  uint64_t h = n * k;
  for (; n > 8; p += 8, n -= 8) h = (h ^ load64(p)) * k;
  uint64_t last;
  if (s.size() >= 8) {
    last = load64(s.data() + s.size() - 8);
  } else if (n >= 4) {
    last = load32(p) | load32(p + n - 4) << 32;
  } else if (n > 0) {
    last = static_cast<uint64_t>(static_cast<unsigned char>(p[0])) | static_cast<uint64_t>(static_cast<unsigned char>(p[n / 2])) << 8 |
           static_cast<uint64_t>(static_cast<unsigned char>(p[n - 1])) << 16;
  } else {
    last = 0;
  }
  h = (h ^ last) * k;
  h ^= h >> 33;  // the finalizer of MurmurHash3: every input bit reaches the low bits the table uses
  h *= 0xFF51AFD7ED558CCDull;
  return h ^ (h >> 33);
}

// Equality of two texts of the same length, inline for short names (overlapping loads, no call).
inline bool sameName(const char* a, const char* b, std::size_t n) {
  auto load64 = [](const char* p) { uint64_t w; std::memcpy(&w, p, 8); return w; };
  auto load32 = [](const char* p) { uint32_t w; std::memcpy(&w, p, 4); return w; };
  if (n > 16) return std::memcmp(a, b, n) == 0;
  if (n >= 8) return load64(a) == load64(b) && load64(a + n - 8) == load64(b + n - 8);
  if (n >= 4) return load32(a) == load32(b) && load32(a + n - 4) == load32(b + n - 4);
  for (std::size_t i = 0; i < n; ++i)
    if (a[i] != b[i]) return false;
  return true;
}

template <class Key, class Value>
class NameMap {
 public:
  // Inserts key -> value; if the key is there already, leaves it and returns its value with false.
  std::pair<Value*, bool> insert(std::string_view key, Value value) {
    if ((count_ + 1) * 4 > slots_.size() * 3) grow();
    uint64_t h = hashName(key);
    Slot& s = probe(key, h);
    if (s.used) return {&s.value, false};
    s = Slot{Key(key), h, std::move(value), true};
    ++count_;
    return {&s.value, true};
  }

  const Value* find(std::string_view key) const {
    if (count_ == 0) return nullptr;
    const Slot& s = const_cast<NameMap*>(this)->probe(key, hashName(key));
    return s.used ? &s.value : nullptr;
  }
  Value* find(std::string_view key) { return const_cast<Value*>(std::as_const(*this).find(key)); }

  // Points an existing key at `key`, an equal text elsewhere (a string_view map's re-read file).
  void rekey(std::string_view key) {
    if (count_ == 0) return;
    Slot& s = probe(key, hashName(key));
    if (s.used) s.key = Key(key);
  }

  void clear() {
    slots_.clear();
    count_ = 0;
  }
  std::size_t size() const { return count_; }

 private:
  struct Slot {
    Key key{};
    uint64_t hash = 0;
    Value value{};
    bool used = false;
  };

  // The slot holding `key`, or the empty slot where it would go. The table is never full.
  Slot& probe(std::string_view key, uint64_t h) {
    std::size_t mask = slots_.size() - 1;
    for (std::size_t i = static_cast<std::size_t>(h) & mask;; i = (i + 1) & mask) {
      Slot& s = slots_[i];
      if (!s.used || (s.hash == h && s.key.size() == key.size() && sameName(s.key.data(), key.data(), key.size()))) return s;
    }
  }

  void grow() {
    std::vector<Slot> old = std::move(slots_);
    slots_.assign(old.empty() ? 16 : old.size() * 2, Slot{});
    for (Slot& s : old)
      if (s.used) probe(s.key, s.hash) = std::move(s);
  }

  std::vector<Slot> slots_;
  std::size_t count_ = 0;
};

}  // namespace labseq::vm
