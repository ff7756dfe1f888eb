// Text into a fixed buffer, as the realtime side's messages are kept: truncated, NUL-terminated,
// never allocating. A cut never splits a UTF-8 character: the text goes on to the journal and
// to clients as JSON, which must be valid UTF-8.
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstring>
#include <string_view>

namespace labseq {

// The length of the longest prefix of text of at most max bytes that ends between characters.
inline std::size_t utf8Fit(std::string_view text, std::size_t max) {
  if (text.size() <= max) return text.size();
  std::size_t n = max;
  // text[n] continues a character: cut before it starts (at most 3 bytes back; more is not UTF-8)
  while (n > 0 && max - n < 3 && (static_cast<unsigned char>(text[n]) & 0xc0) == 0x80) --n;
  return (static_cast<unsigned char>(text[n]) & 0xc0) == 0x80 ? max : n;
}

// The length of s without a last character that was cut short (s ends where its text was cut and
// what followed is unknown, as after vsnprintf).
inline std::size_t utf8Complete(std::string_view s) {
  std::size_t i = s.size();
  while (i > 0 && s.size() - i < 3 && (static_cast<unsigned char>(s[i - 1]) & 0xc0) == 0x80) --i;  // back over continuation bytes
  if (i == 0 || (static_cast<unsigned char>(s[i - 1]) & 0xc0) == 0x80) return s.size();
  const auto lead = static_cast<unsigned char>(s[i - 1]);
  const std::size_t need = lead < 0x80 ? 1 : lead >= 0xf0 ? 4 : lead >= 0xe0 ? 3 : lead >= 0xc0 ? 2 : 1;
  return s.size() - (i - 1) >= need ? s.size() : i - 1;
}

inline void copyText(std::string_view text, char* out, std::size_t size) {
  if (size == 0) return;
  const std::size_t n = utf8Fit(text, size - 1);
  std::memcpy(out, text.data(), n);
  out[n] = 0;
}

}  // namespace labseq
