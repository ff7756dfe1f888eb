// One row of the journal, as written and as listed by `labseq journal`.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

namespace labseq::state {

using Seq = std::int64_t;  // journal sequence number, contiguous from 1

// Loss: an operator accepted that committed records were lost (StateMachine::acceptLoss).
enum class RecordKind { Created, Start, End, Change, Override, Sample, Migrated, Loss };
enum class Outcome { Success, Failed, Aborted, Refused, Interrupted };

std::string_view to_string(RecordKind k);
std::string_view to_string(Outcome o);
std::optional<RecordKind> parseKind(std::string_view s);
std::optional<Outcome> parseOutcome(std::string_view s);
// A record's time as people read it: "2026-12-17T19:10:15.123Z" (UTC, milliseconds).
std::string isoTime(std::int64_t ns);

struct Record {
  Seq seq = 0;               // assigned by Journal::commit
  std::int64_t timeNs = 0;  // wall clock, ns since the Unix epoch; when 0, assigned by Journal::commit
  RecordKind kind = RecordKind::Sample;
  Seq invocation = 0;  // start/end/change rows: seq of the invocation's start row (0 = none)
  // start rows
  std::string function, arguments, required, changes;
  // end rows
  std::optional<Outcome> outcome;
  // change and override rows; nullopt = unknown
  std::string attribute;
  std::optional<std::string> oldValue, newValue;
  // override/loss: who and reason (message); end: message; change: cause; created/migrated: schema
  std::string who, message;
  // sample rows: key and JSON text
  std::string key, value;
};

// One human-readable line, e.g. "42 2026-12-12T16:20:01.123Z end #40 HoldTubePipette failed: gripper slipped".
// Free text (reasons, names, arguments, sample values) is escaped: it can neither end the line nor
// carry terminal escapes.
std::string formatRecord(const Record& r);

// `text` with control characters, C1 controls, invalid UTF-8 and backslashes escaped (\n, \t, \r,
// \\, \xNN, \u0080..\u009F); printable text, UTF-8 included, passes unchanged. For logs and listings.
std::string escapeText(std::string_view text);

}  // namespace labseq::state
