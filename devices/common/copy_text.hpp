// Text into a fixed buffer, as the realtime side's messages are kept: truncated, NUL-terminated,
// never allocating.
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstring>
#include <string_view>

namespace labseq {

inline void copyText(std::string_view text, char* out, std::size_t size) {
  if (size == 0) return;
  const std::size_t n = std::min(text.size(), size - 1);
  std::memcpy(out, text.data(), n);
  out[n] = 0;
}

}  // namespace labseq
