// The live attribute state, guarded by the journal: nothing changes in memory before it is committed.
#pragma once

#include <filesystem>
#include <map>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "devices/common/result.hpp"
#include "runtime/state/journal.hpp"
#include "runtime/state/record.hpp"
#include "runtime/state/schema.hpp"

namespace labseq::state {

using InvocationId = Seq;  // the seq of the invocation's start record

// Why REQUIRES does not hold: every failing term with the live value.
struct Refusal {
  struct Failure {
    AttrIndex attr;
    Value current;  // may be kUnknown
    Value required;
  };
  std::vector<Failure> failures;
  // "requires holding=charger, but holding is false; ..."
  std::string message(const Schema& schema) const;
};

class StateMachine {
 public:
  // Opens the existing journal and recovers the last committed state. Invocations that were
  // started but never ended are closed as `interrupted` and their CHANGES attributes become unknown.
  // A journal of another attribute set is refused unless `change` is SchemaChange::Migrate. A missing
  // journal is refused (ErrorCode::NotFound): only create() makes one.
  static Result<StateMachine> open(const std::filesystem::path& journal, const Schema& schema,
                                   SchemaChange change = SchemaChange::Refuse);
  // Creates a new journal in the initial state (Journal::create: refuses an existing file) and opens it.
  static Result<StateMachine> create(const std::filesystem::path& journal, const Schema& schema);
  // The operator's decision after open() refused a journal that lost committed records: continue
  // from what the journal holds. One transaction journals a `loss` record (what is missing, who,
  // why) and makes every attribute unknown (the lost records may have changed any of them); the
  // watermark then follows the journal again. Invalid if the journal shows no loss.
  static Result<StateMachine> acceptLoss(const std::filesystem::path& journal, const Schema& schema,
                                         std::string_view reason, std::string_view who);

  const Schema& schema() const { return journal_.schema(); }
  Value value(AttrIndex a) const { return values_[a]; }
  std::span<const Value> values() const { return values_; }
  // Start records closed as interrupted by open(), oldest first.
  const std::vector<Record>& interruptedAtOpen() const { return interrupted_; }

  // nullopt if every term holds; a term on an unknown attribute never holds.
  std::optional<Refusal> check(std::span<const Condition> required) const;

  // Journals the start and checks REQUIRES. Refused (ErrorCode::Refused): journaled as a start plus
  // a `refused` end, nothing else changes.
  Result<InvocationId> begin(std::string_view function, std::string_view arguments,
                             std::span<const Condition> required, std::span<const Condition> changes);
  // Applies the invocation's CHANGES atomically with its `success` end record.
  Result<void> complete(InvocationId id, std::string_view message = {});
  // The invocation's CHANGES attributes become unknown, with a `failed` / `aborted` end record.
  Result<void> fail(InvocationId id, std::string_view reason);
  Result<void> abort(InvocationId id, std::string_view reason);
  // The same, but the host says which attributes the failure may have changed (docs/host.md): those
  // become unknown, whether or not the CHANGES name them; the CHANGES it leaves out keep their value.
  Result<void> fail(InvocationId id, std::string_view reason, std::span<const AttrIndex> unknown);
  Result<void> abort(InvocationId id, std::string_view reason, std::span<const AttrIndex> unknown);
  // Operator sets a value (kUnknown allowed); reason and who are required and journaled.
  Result<void> overrideValue(AttrIndex a, Value v, std::string_view reason, std::string_view who);
  // A lab data row (barcode, cell count, fridge position); `json` must be valid JSON text.
  Result<Seq> recordSample(std::string_view key, std::string_view json);

  const Journal& journal() const { return journal_; }

 private:
  // Loads the snapshot and closes the invocations left open (open, create and acceptLoss end here).
  static Result<StateMachine> recover(Journal journal);
  struct Active {
    std::string function;
    std::vector<Condition> changes;
  };
  StateMachine(Journal journal, std::vector<Value> values);
  Result<void> finish(InvocationId id, Outcome outcome, std::string_view message, const std::span<const AttrIndex>* unknown = nullptr);
  Result<void> closeInterrupted(const Record& start);

  Journal journal_;
  std::vector<Value> values_;
  std::map<InvocationId, Active> active_;
  std::vector<Record> interrupted_;
};

}  // namespace labseq::state
