#pragma once
// printf into a std::string, for messages and notes off the realtime path (cut at 511 bytes).
#include <cstdarg>
#include <cstdio>
#include <string>

namespace labseq {

inline std::string formatText(const char* f, ...) __attribute__((format(printf, 1, 2)));
inline std::string formatText(const char* f, ...) {
  char buf[512];
  va_list ap;
  va_start(ap, f);
  std::vsnprintf(buf, sizeof buf, f, ap);
  va_end(ap);
  return buf;
}

}  // namespace labseq
