#include "runtime/state/record.hpp"

#include <array>
#include <cstdio>
#include <ctime>

namespace labseq::state {
namespace {

constexpr std::array<std::string_view, 8> kKinds{"created", "start",  "end",      "change",
                                                 "override", "sample", "migrated", "loss"};
constexpr std::array<std::string_view, 5> kOutcomes{"success", "failed", "aborted", "refused", "interrupted"};

std::string valueText(const std::optional<std::string>& v) { return v ? escapeText(*v) : "unknown"; }

// The length of the valid UTF-8 sequence at the start of `s` (2..4), or 0.
std::size_t utf8Length(std::string_view s) {
  const auto b = [&](std::size_t i) { return static_cast<unsigned char>(s[i]); };
  const unsigned char c = b(0);
  const std::size_t n = c >= 0xF0 && c <= 0xF4 ? 4 : c >= 0xE0 && c < 0xF0 ? 3 : c >= 0xC2 && c < 0xE0 ? 2 : 0;
  if (n == 0 || s.size() < n) return 0;
  for (std::size_t i = 1; i < n; ++i)
    if ((b(i) & 0xC0) != 0x80) return 0;
  if (n == 3 && ((c == 0xE0 && b(1) < 0xA0) || (c == 0xED && b(1) >= 0xA0))) return 0;  // overlong, surrogate
  if (n == 4 && ((c == 0xF0 && b(1) < 0x90) || (c == 0xF4 && b(1) >= 0x90))) return 0;  // overlong, > U+10FFFF
  return n;
}

}  // namespace

std::string isoTime(std::int64_t ns) {
  const std::time_t secs = static_cast<std::time_t>(ns / 1'000'000'000);
  std::tm tm{};
  gmtime_r(&secs, &tm);
  char buf[40];
  const auto n = std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%S", &tm);
  char ms[16];
  std::snprintf(ms, sizeof ms, ".%03dZ", static_cast<int>((ns / 1'000'000) % 1000));
  return std::string(buf, n) + ms;
}

std::string escapeText(std::string_view text) {
  std::string out;
  out.reserve(text.size());
  char buf[8];
  for (std::size_t i = 0; i < text.size();) {
    const unsigned char c = static_cast<unsigned char>(text[i]);
    const std::size_t n = c >= 0x80 ? utf8Length(text.substr(i)) : 0;
    if (c == '\\') {
      out += "\\\\";
    } else if (c == '\n' || c == '\t' || c == '\r') {
      out += c == '\n' ? "\\n" : c == '\t' ? "\\t" : "\\r";
    } else if (c >= 0x20 && c < 0x7F) {
      out += static_cast<char>(c);
    } else if (n == 2 && c == 0xC2 && static_cast<unsigned char>(text[i + 1]) < 0xA0) {
      // C1 controls (U+0080..U+009F): CSI and friends on some terminals
      std::snprintf(buf, sizeof buf, "\\u%04X", static_cast<unsigned>(static_cast<unsigned char>(text[i + 1])));
      out += buf;
    } else if (n > 0) {
      out.append(text.substr(i, n));
    } else {
      std::snprintf(buf, sizeof buf, "\\x%02X", static_cast<unsigned>(c));
      out += buf;
    }
    i += n > 0 ? n : 1;
  }
  return out;
}

std::string_view to_string(RecordKind k) { return kKinds[static_cast<std::size_t>(k)]; }
std::string_view to_string(Outcome o) { return kOutcomes[static_cast<std::size_t>(o)]; }

std::optional<RecordKind> parseKind(std::string_view s) {
  for (std::size_t i = 0; i < kKinds.size(); ++i)
    if (kKinds[i] == s) return static_cast<RecordKind>(i);
  return std::nullopt;
}

std::optional<Outcome> parseOutcome(std::string_view s) {
  for (std::size_t i = 0; i < kOutcomes.size(); ++i)
    if (kOutcomes[i] == s) return static_cast<Outcome>(i);
  return std::nullopt;
}

std::string formatRecord(const Record& r) {
  std::string out = std::to_string(r.seq) + " " + isoTime(r.timeNs) + " " + std::string(to_string(r.kind));
  const std::string inv = r.invocation ? " #" + std::to_string(r.invocation) : "";
  const auto e = [](const std::string& s) { return escapeText(s); };
  switch (r.kind) {
    case RecordKind::Created:
    case RecordKind::Migrated:
      return out + " " + e(r.message);
    case RecordKind::Start:
      return out + inv + " " + e(r.function) + "(" + e(r.arguments) + ") REQUIRES " + e(r.required) + " CHANGES " +
             e(r.changes);
    case RecordKind::End:
      return out + inv + " " + std::string(r.outcome ? to_string(*r.outcome) : "?") +
             (r.message.empty() ? "" : ": " + e(r.message));
    case RecordKind::Change:
      return out + inv + " " + e(r.attribute) + ": " + valueText(r.oldValue) + " -> " + valueText(r.newValue) +
             " (" + e(r.message) + ")";
    case RecordKind::Override:
      return out + " " + e(r.attribute) + ": " + valueText(r.oldValue) + " -> " + valueText(r.newValue) + " by " +
             e(r.who) + ": " + e(r.message);
    case RecordKind::Sample:
      return out + " " + e(r.key) + " = " + e(r.value);
    case RecordKind::Loss:
      return out + " by " + e(r.who) + ": " + e(r.message);
  }
  return out;
}

}  // namespace labseq::state
