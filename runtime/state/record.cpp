#include "runtime/state/record.hpp"

#include <array>
#include <cstdio>
#include <ctime>

namespace labseq::state {
namespace {

constexpr std::array<std::string_view, 7> kKinds{"created", "start", "end", "change", "override", "sample", "migrated"};
constexpr std::array<std::string_view, 5> kOutcomes{"success", "failed", "aborted", "refused", "interrupted"};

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

std::string valueText(const std::optional<std::string>& v) { return v ? *v : "unknown"; }

}  // namespace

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
  switch (r.kind) {
    case RecordKind::Created:
    case RecordKind::Migrated:
      return out + " " + r.message;
    case RecordKind::Start:
      return out + inv + " " + r.function + "(" + r.arguments + ") REQUIRES " + r.required + " CHANGES " +
             r.changes;
    case RecordKind::End:
      return out + inv + " " + std::string(r.outcome ? to_string(*r.outcome) : "?") +
             (r.message.empty() ? "" : ": " + r.message);
    case RecordKind::Change:
      return out + inv + " " + r.attribute + ": " + valueText(r.oldValue) + " -> " + valueText(r.newValue) +
             " (" + r.message + ")";
    case RecordKind::Override:
      return out + " " + r.attribute + ": " + valueText(r.oldValue) + " -> " + valueText(r.newValue) +
             " by " + r.who + ": " + r.message;
    case RecordKind::Sample:
      return out + " " + r.key + " = " + r.value;
  }
  return out;
}

}  // namespace labseq::state
