#include "runtime/state/state_machine.hpp"

#include <chrono>

#include <nlohmann/json.hpp>

namespace labseq::state {
namespace {

Error invalid(std::string message) { return Error{ErrorCode::Invalid, std::move(message)}; }

std::optional<std::string> nameOrUnknown(const Schema& s, AttrIndex a, Value v) {
  if (v == kUnknown) return std::nullopt;
  return std::string(s.valueName(a, v));
}

Record changeRecord(const Schema& s, InvocationId inv, AttrIndex a, Value from, Value to, std::string cause) {
  Record r;
  r.kind = RecordKind::Change;
  r.invocation = inv;
  r.attribute = s.attribute(a).name;
  r.oldValue = nameOrUnknown(s, a, from);
  r.newValue = nameOrUnknown(s, a, to);
  r.message = std::move(cause);
  return r;
}

Record endRecord(InvocationId inv, Outcome outcome, std::string_view message) {
  Record r;
  r.kind = RecordKind::End;
  r.invocation = inv;
  r.outcome = outcome;
  r.message = std::string(message);
  return r;
}

}  // namespace

std::string Refusal::message(const Schema& schema) const {
  std::string out;
  for (const Failure& f : failures) {
    out += out.empty() ? "requires " : "; requires ";
    out += schema.format(Condition{f.attr, f.required}) + ", but " + schema.attribute(f.attr).name + " is " +
           std::string(schema.valueName(f.attr, f.current));
    if (f.current == kUnknown)
      out += " (an earlier function failed or was interrupted; an operator must set it with `labseq state set " +
             schema.attribute(f.attr).name + "=VALUE --reason ...`)";
  }
  return out;
}

StateMachine::StateMachine(Journal journal, std::vector<Value> values)
    : journal_(std::move(journal)), values_(std::move(values)), lastSeq_(journal_.lastSeq()) {}

namespace {
// The writer must not be inside a commit of the journal that is being moved.
Journal&& idleJournal(StateMachine& from, Journal& journal) {
  (void)from.waitFlushed();
  return std::move(journal);
}
}  // namespace

StateMachine::StateMachine(StateMachine&& o) noexcept
    : journal_(idleJournal(o, o.journal_)),
      values_(std::move(o.values_)),
      active_(std::move(o.active_)),
      interrupted_(std::move(o.interrupted_)),
      lastSeq_(o.lastSeq_),
      writer_(std::move(o.writer_)),
      failureApplied_(o.failureApplied_) {
  if (writer_) writer_->rebind(journal_);
}

StateMachine& StateMachine::operator=(StateMachine&& o) noexcept {
  if (this == &o) return *this;
  writer_.reset();  // writes what this machine handed over, before its journal goes
  journal_ = idleJournal(o, o.journal_);
  values_ = std::move(o.values_);
  active_ = std::move(o.active_);
  interrupted_ = std::move(o.interrupted_);
  lastSeq_ = o.lastSeq_;
  writer_ = std::move(o.writer_);
  failureApplied_ = o.failureApplied_;
  if (writer_) writer_->rebind(journal_);
  return *this;
}

StateMachine::~StateMachine() = default;  // the writer (declared after the journal) writes its queue first

void StateMachine::writeBehind() {
  if (!writer_) writer_ = std::make_unique<JournalWriter>(journal_, values_);
}

Result<Seq> StateMachine::commit(Batch batch) {
  if (!writer_) {
    auto c = journal_.commit(batch.records, batch.updates);
    if (c) lastSeq_ = *c;
    return c;
  }
  if (writer_->failed())
    return Error{ErrorCode::Io, "journal " + journal_.path().string() + ": refusing to write after an earlier failure (" +
                                    writer_->failure() + "); reopen it"};
  // Stamped now: the time of the event, not of the disk write.
  const auto now = std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now().time_since_epoch()).count();
  for (Record& r : batch.records) r.timeNs = now;
  lastSeq_ += static_cast<Seq>(batch.records.size());
  writer_->submit(std::move(batch));
  return lastSeq_;
}

StateMachine::Flush StateMachine::flushed() {
  if (!writer_) return Flush::Done;
  const bool idle = writer_->idle();  // read first: a failure is published before its commit counts
  if (writer_->failed()) {
    if (!failureApplied_) {
      // Honest again: what the journal holds, not what was handed over after the failure.
      writer_->waitIdle();
      values_ = writer_->recoverableValues();
      failureApplied_ = true;
    }
    return Flush::Failed;
  }
  return idle ? Flush::Done : Flush::Pending;
}

Result<void> StateMachine::waitFlushed() {
  if (!writer_) return {};
  writer_->waitIdle();
  if (flushed() == Flush::Failed) return Error{ErrorCode::Io, writer_->failure()};
  return {};
}

Result<std::vector<Record>> StateMachine::history(const HistoryFilter& filter) {
  if (writer_) writer_->waitIdle();
  return journal_.history(filter);
}

Result<StateMachine> StateMachine::open(const std::filesystem::path& path, const Schema& schema,
                                        SchemaChange change) {
  auto journal = Journal::open(path, schema, Access::Write, change);
  if (!journal) return journal.error();
  return recover(std::move(*journal));
}

Result<StateMachine> StateMachine::create(const std::filesystem::path& path, const Schema& schema) {
  auto journal = Journal::create(path, schema);
  if (!journal) return journal.error();
  return recover(std::move(*journal));
}

Result<StateMachine> StateMachine::acceptLoss(const std::filesystem::path& path, const Schema& schema,
                                              std::string_view reason, std::string_view who) {
  if (reason.empty()) return invalid("accepting a loss of journal records needs a reason");
  if (who.empty()) return invalid("accepting a loss of journal records needs the operator's name");
  auto journal = Journal::open(path, schema, Access::Write, SchemaChange::Refuse, Loss::Accept);
  if (!journal) return journal.error();
  if (journal->loss().empty())
    return invalid("journal " + path.string() + " shows no loss of committed records: nothing to accept");
  auto values = journal->loadSnapshot();
  if (!values) return values.error();
  std::vector<Record> records(1);
  records[0].kind = RecordKind::Loss;
  records[0].who = std::string(who);
  records[0].message = journal->loss() + "; accepted: " + std::string(reason);
  std::vector<SnapshotUpdate> updates;
  for (AttrIndex a = 0; a < schema.size(); ++a) {
    if ((*values)[a] == kUnknown) continue;
    records.push_back(changeRecord(schema, 0, a, (*values)[a], kUnknown, "journal records lost"));
    updates.push_back({a, kUnknown});
  }
  if (auto c = journal->commit(records, updates); !c) return c.error();
  return recover(std::move(*journal));
}

Result<StateMachine> StateMachine::recover(Journal journal) {
  auto values = journal.loadSnapshot();
  if (!values) return values.error();
  auto open = journal.openInvocations();
  if (!open) return open.error();
  StateMachine sm(std::move(journal), std::move(*values));
  for (const Record& start : *open)
    if (auto r = sm.closeInterrupted(start); !r) return r.error();
  return sm;
}

Result<void> StateMachine::closeInterrupted(const Record& start) {
  auto changes = schema().parseConditions(start.changes);
  if (!changes)
    return Error{ErrorCode::Corrupt, "journal " + journal_.path().string() + ": start record " +
                                         std::to_string(start.seq) + ": " + changes.error().message};
  active_[start.seq] = Active{start.function, std::move(*changes)};
  if (auto r = finish(start.seq, Outcome::Interrupted, "the process ended before the function finished"); !r)
    return r;
  interrupted_.push_back(start);
  return {};
}

std::optional<Refusal> StateMachine::check(std::span<const Condition> required) const {
  Refusal refusal;
  for (const Condition& c : required)
    if (values_[c.attr] != c.value) refusal.failures.push_back({c.attr, values_[c.attr], c.value});
  if (refusal.failures.empty()) return std::nullopt;
  return refusal;
}

Result<InvocationId> StateMachine::begin(std::string_view function, std::string_view arguments,
                                         std::span<const Condition> required, std::span<const Condition> changes) {
  if (function.empty()) return invalid("begin: the function name is empty");
  if (auto r = schema().validate(required, std::string(function) + " REQUIRES"); !r) return r.error();
  if (auto r = schema().validate(changes, std::string(function) + " CHANGES"); !r) return r.error();
  const InvocationId id = lastSeq_ + 1;
  Record start;
  start.kind = RecordKind::Start;
  start.invocation = id;
  start.function = std::string(function);
  start.arguments = std::string(arguments);
  start.required = schema().format(required);
  start.changes = schema().format(changes);
  const auto refusal = check(required);
  if (!refusal) {
    Batch batch;
    batch.records.push_back(std::move(start));
    batch.opens = id;
    for (const Condition& c : changes) batch.opensChanges.push_back(c.attr);
    if (auto c = commit(std::move(batch)); !c) return c.error();
    active_[id] = Active{std::string(function), std::vector<Condition>(changes.begin(), changes.end())};
    return id;
  }
  const std::string why = refusal->message(schema());
  Batch batch;
  batch.records.push_back(std::move(start));
  batch.records.push_back(endRecord(id, Outcome::Refused, why));
  if (auto c = commit(std::move(batch)); !c) return c.error();
  return Error{ErrorCode::Refused, std::string(function) + " refused: " + why};
}

Result<void> StateMachine::finish(InvocationId id, Outcome outcome, std::string_view message, const std::span<const AttrIndex>* unknown) {
  auto it = active_.find(id);
  if (it == active_.end())
    return Error{ErrorCode::NotActive, "invocation #" + std::to_string(id) + " is not running"};
  const Active& act = it->second;
  const std::string cause = act.function + " " + std::string(outcome == Outcome::Success ? "completed" : to_string(outcome));
  std::vector<Record> records{endRecord(id, outcome, message)};
  std::vector<SnapshotUpdate> updates;
  auto change = [&](AttrIndex a, Value to) {
    if (values_[a] == to) return;
    for (const SnapshotUpdate& u : updates)
      if (u.attr == a) return;
    records.push_back(changeRecord(schema(), id, a, values_[a], to, cause));
    updates.push_back({a, to});
  };
  if (unknown) {
    for (AttrIndex a : *unknown)
      if (a < schema().size()) change(a, kUnknown);
  } else {
    for (const Condition& c : act.changes) change(c.attr, outcome == Outcome::Success ? c.value : kUnknown);
  }
  Batch batch{std::move(records), updates, 0, {}, id};
  if (auto r = commit(std::move(batch)); !r) return r.error();
  for (const SnapshotUpdate& u : updates) values_[u.attr] = u.value;  // only after the commit returned (or was handed over)
  active_.erase(it);
  return {};
}

Result<void> StateMachine::complete(InvocationId id, std::string_view message) {
  return finish(id, Outcome::Success, message);
}

Result<void> StateMachine::fail(InvocationId id, std::string_view reason) {
  return finish(id, Outcome::Failed, reason);
}

Result<void> StateMachine::abort(InvocationId id, std::string_view reason) {
  return finish(id, Outcome::Aborted, reason);
}

Result<void> StateMachine::fail(InvocationId id, std::string_view reason, std::span<const AttrIndex> unknown) {
  return finish(id, Outcome::Failed, reason, &unknown);
}

Result<void> StateMachine::abort(InvocationId id, std::string_view reason, std::span<const AttrIndex> unknown) {
  return finish(id, Outcome::Aborted, reason, &unknown);
}

Result<void> StateMachine::overrideValue(AttrIndex a, Value v, std::string_view reason, std::string_view who) {
  if (a >= schema().size()) return invalid("override: attribute index " + std::to_string(a) + " out of range");
  if (v != kUnknown && v >= schema().attribute(a).domain.size())
    return invalid("override: value index " + std::to_string(v) + " out of range for '" + schema().attribute(a).name + "'");
  if (reason.empty()) return invalid("override of '" + schema().attribute(a).name + "' needs a reason");
  if (who.empty()) return invalid("override of '" + schema().attribute(a).name + "' needs the operator's name");
  Record r = changeRecord(schema(), 0, a, values_[a], v, std::string(reason));
  r.kind = RecordKind::Override;
  r.who = std::string(who);
  Batch batch;
  batch.records.push_back(std::move(r));
  batch.updates.push_back({a, v});
  if (auto c = commit(std::move(batch)); !c) return c.error();
  values_[a] = v;
  return {};
}

Result<Seq> StateMachine::recordSample(std::string_view key, std::string_view json) {
  if (key.empty()) return invalid("sample record: the key is empty");
  if (!nlohmann::json::accept(json)) return invalid("sample record '" + std::string(key) + "': value is not valid JSON");
  Record r;
  r.kind = RecordKind::Sample;
  r.key = std::string(key);
  r.value = std::string(json);
  Batch batch;
  batch.records.push_back(std::move(r));
  return commit(std::move(batch));
}

}  // namespace labseq::state
