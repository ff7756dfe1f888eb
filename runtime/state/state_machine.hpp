// The live attribute state, guarded by the journal. Written through (the default), nothing changes
// in memory before it is committed. Written behind (writeBehind(), the host's realtime loop), the
// values change at once and the commits are written on the journal's own thread; whoever is about
// to act on the state (the VM before a motion, the host before it reports an end) asks flushed()
// first, so nothing moves and nothing is reported before the state that allows it is durable.
#pragma once

#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "devices/common/result.hpp"
#include "runtime/state/journal.hpp"
#include "runtime/state/journal_writer.hpp"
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

  // The journal's file and schema (the writer's thread may be committing: read its records with
  // history()).
  const Journal& journal() const { return journal_; }
  // Journal::history, after everything handed over is written.
  Result<std::vector<Record>> history(const HistoryFilter& filter);

  // Write-behind from now on (call once the machine is in its final place; moves wait for the
  // writer). Every method above keeps its contract, except that an I/O error of a queued commit is
  // reported by flushed() (and by every later write, refused at once) instead of by the method.
  void writeBehind();
  enum class Flush { Done, Pending, Failed };
  // Done: everything handed over is durable. Failed: a commit failed; the values are back to what
  // a restart would recover from the journal (its values, the CHANGES of the invocations it holds
  // open unknown), and failure() says why.
  Flush flushed();
  std::string failure() const { return writer_ ? writer_->failure() : std::string(); }
  // Blocks until flushed() is not Pending; the error if it failed. For operator actions and tools.
  Result<void> waitFlushed();

  StateMachine(StateMachine&& other) noexcept;
  StateMachine& operator=(StateMachine&& other) noexcept;
  ~StateMachine();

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
  // One transaction: written now, or handed to the writer; the last record's seq.
  Result<Seq> commit(Batch batch);

  Journal journal_;
  std::vector<Value> values_;
  std::map<InvocationId, Active> active_;
  std::vector<Record> interrupted_;
  Seq lastSeq_ = 0;  // the last seq written or handed over (the journal assigns the same, in order)
  std::unique_ptr<JournalWriter> writer_;
  bool failureApplied_ = false;
};

}  // namespace labseq::state
