// labseq state / state set / journal: the live state and its history, and the operator override.
#include <cstdlib>
#include <iostream>
#include <optional>
#include <span>
#include <unistd.h>

#include "builtins/standard.hpp"
#include "cli/commands.hpp"
#include "runtime/database.hpp"
#include "runtime/journaled_gate.hpp"
#include "runtime/state/state_machine.hpp"

namespace labseq::cli {

std::string defaultJournal() {
  const char* env = std::getenv("LABSEQ_JOURNAL");
  return env && *env ? env : "labseq.journal";
}

namespace {

struct StateOptions {
  std::string journal = defaultJournal();
  std::vector<std::string> roots;
};

// The journal's schema comes from the scripts' attribute declarations.
std::optional<state::Schema> scriptSchema(const StateOptions& o, std::string& error) {
  vm::BuiltinTable table;
  builtins::registerStandard(table, nullptr);
  Database db(o.roots.empty() ? defaultRoots() : o.roots, table);
  db.refresh();
  if (!db.lastGood()) {
    error = "the script database has errors (run labseq lint); its attributes are the journal's schema";
    return std::nullopt;
  }
  auto schema = schemaOf(*db.lastGood());
  if (!schema) {
    error = schema.error().message;
    return std::nullopt;
  }
  return std::move(*schema);
}

std::unique_ptr<state::Journal> openJournalReadOnly(const StateOptions& o, std::string& error) {
  auto schema = scriptSchema(o, error);
  if (!schema) return nullptr;
  auto j = state::Journal::open(o.journal, *schema, state::Access::ReadOnly);
  if (!j) {
    error = j.error().message;
    return nullptr;
  }
  return std::make_unique<state::Journal>(std::move(*j));
}

std::unique_ptr<state::StateMachine> openState(const StateOptions& o, std::string& error) {
  auto schema = scriptSchema(o, error);
  if (!schema) return nullptr;
  auto sm = state::StateMachine::open(o.journal, *schema);
  if (!sm) {
    error = sm.error().message;
    return nullptr;
  }
  return std::make_unique<state::StateMachine>(std::move(*sm));
}

void printState(const state::Schema& schema, std::span<const state::Value> values) {
  for (state::AttrIndex a = 0; a < schema.size(); ++a) {
    const auto& attr = schema.attribute(a);
    state::Value v = values[a];
    std::cout << attr.name << '=' << (v == state::kUnknown ? "unknown" : std::string(schema.valueName(a, v)))
              << (attr.reasonability ? "  (reasonability)" : "") << '\n';
  }
}

// A reader's warning: the journal lost committed records (a writer refuses to open it).
void warnLoss(const state::Journal& j, const char* command) {
  std::cerr << command << ": WARNING: journal " << j.path().string() << ": committed records were lost: "
            << state::escapeText(j.loss())
            << ". A server refuses to start on it; after checking the lab, run labseq state accept-loss --reason ...\n";
}

void addCommonOptions(CLI::App* sub, StateOptions& o) {
  sub->add_option("--journal", o.journal, "The state journal (default: $LABSEQ_JOURNAL or ./labseq.journal)");
  sub->add_option("--db", o.roots, "Script database roots (default: scripts stdlib)");
}

}  // namespace

void addState(CLI::App& app, int& exitCode) {
  auto o = std::make_shared<StateOptions>();
  CLI::App* sub = app.add_subcommand("state", "Show the live state (read-only: no lock, no recovery); `state set` overrides it");
  addCommonOptions(sub, *o);
  struct SetOptions {
    std::string assignment, reason, who;
  };
  auto s = std::make_shared<SetOptions>();
  const char* user = std::getenv("USER");
  s->who = user ? user : "operator";
  CLI::App* set = sub->add_subcommand("set", "Operator override: set ATTR=VALUE (or unknown), journaled with the reason");
  set->add_option("assignment", s->assignment, "ATTR=VALUE")->required();
  set->add_option("--reason", s->reason, "Why the operator knows this (journaled)")->required();
  set->add_option("--who", s->who, "Who sets it (default: $USER)");
  addCommonOptions(set, *o);
  CLI::App* init = sub->add_subcommand("init", "Create a new journal in the scripts' initial state (refuses an existing file)");
  addCommonOptions(init, *o);
  CLI::App* accept = sub->add_subcommand(
      "accept-loss", "After a detected loss of committed records: continue from what the journal holds (journaled; every attribute becomes unknown)");
  accept->add_option("--reason", s->reason, "What the operator checked in the lab (journaled)")->required();
  accept->add_option("--who", s->who, "Who decides (default: $USER)");
  addCommonOptions(accept, *o);
  init->callback([o, &exitCode] {
    std::string error;
    auto schema = scriptSchema(*o, error);
    if (!schema) {
      std::cerr << "labseq state init: " << error << '\n';
      exitCode = 1;
      return;
    }
    auto sm = state::StateMachine::create(o->journal, *schema);
    if (!sm) {
      std::cerr << "labseq state init: " << sm.error().message << '\n';
      exitCode = 1;
      return;
    }
    std::cout << "created journal " << o->journal << '\n';
    printState(sm->schema(), sm->values());
    exitCode = 0;
  });
  accept->callback([o, s, &exitCode] {
    std::string error;
    auto schema = scriptSchema(*o, error);
    if (!schema) {
      std::cerr << "labseq state accept-loss: " << error << '\n';
      exitCode = 1;
      return;
    }
    auto sm = state::StateMachine::acceptLoss(o->journal, *schema, s->reason, s->who);
    if (!sm) {
      std::cerr << "labseq state accept-loss: " << sm.error().message << '\n';
      exitCode = 1;
      return;
    }
    std::cout << "journaled: " << state::escapeText(sm->journal().loss()) << "; accepted by " << state::escapeText(s->who)
              << "\nevery attribute is unknown: set each after checking the lab (labseq state set ATTR=VALUE --reason ...)\n";
    printState(sm->schema(), sm->values());
    exitCode = 0;
  });
  sub->callback([o, sub, &exitCode] {
    if (sub->got_subcommand("set") || sub->got_subcommand("init") || sub->got_subcommand("accept-loss")) return;
    std::string error;
    // Read-only: works beside a running server, and after a crash leaves the recovery to the next
    // writer (which journals the interrupted invocations and reports them).
    auto j = openJournalReadOnly(*o, error);
    if (!j) {
      std::cerr << "labseq state: " << error << '\n';
      exitCode = 1;
      return;
    }
    auto values = j->loadSnapshot();
    auto open = values ? j->openInvocations() : Result<std::vector<state::Record>>(values.error());
    if (!open) {
      std::cerr << "labseq state: " << open.error().message << '\n';
      exitCode = 1;
      return;
    }
    printState(j->schema(), *values);
    for (const auto& r : *open)
      std::cout << "note: '" << state::escapeText(r.function) << "' (#" << r.seq
                << ") has no end record: it is running, or its process stopped (then the next start closes it as "
                   "interrupted and its changes become unknown)\n";
    exitCode = 0;
    if (!j->loss().empty()) {
      warnLoss(*j, "labseq state");
      exitCode = 1;
    }
  });
  set->callback([o, s, &exitCode] {
    std::string error;
    auto sm = openState(*o, error);
    if (!sm) {
      std::cerr << "labseq state set: " << error << '\n';
      exitCode = 1;
      return;
    }
    auto eq = s->assignment.find('=');
    if (eq == std::string::npos) {
      std::cerr << "labseq state set: expected ATTR=VALUE, got '" << s->assignment << "'\n";
      exitCode = 1;
      return;
    }
    std::string attr = s->assignment.substr(0, eq), value = s->assignment.substr(eq + 1);
    auto a = sm->schema().findAttribute(attr);
    if (!a) {
      std::cerr << "labseq state set: " << a.error().message << '\n';
      exitCode = 1;
      return;
    }
    state::Value v = state::kUnknown;
    if (value != "unknown") {
      auto found = sm->schema().findValue(*a, value);
      if (!found) {
        std::cerr << "labseq state set: " << found.error().message << '\n';
        exitCode = 1;
        return;
      }
      v = *found;
    }
    auto r = sm->overrideValue(*a, v, s->reason, s->who);
    if (!r) {
      std::cerr << "labseq state set: " << r.error().message << '\n';
      exitCode = 1;
      return;
    }
    std::cout << attr << '=' << value << " (journaled: " << state::escapeText(s->reason) << ")\n";
    exitCode = 0;
  });
}

void addJournal(CLI::App& app, int& exitCode) {
  auto o = std::make_shared<StateOptions>();
  auto limit = std::make_shared<int64_t>(50);
  auto kind = std::make_shared<std::string>();
  CLI::App* sub = app.add_subcommand("journal", "List the journal: invocations, state changes, overrides, sample records");
  addCommonOptions(sub, *o);
  sub->add_option("--limit", *limit, "Show the latest N records (default 50)");
  sub->add_option("--kind", *kind, "Only records of this kind");
  sub->callback([o, limit, kind, &exitCode] {
    std::string error;
    // Read-only: takes no writer lock (a running server may hold it) and never writes.
    auto sm = openJournalReadOnly(*o, error);
    if (!sm) {
      std::cerr << "labseq journal: " << error << '\n';
      exitCode = 1;
      return;
    }
    state::HistoryFilter filter;
    filter.limit = *limit;
    if (!kind->empty()) {
      filter.kind = state::parseKind(*kind);
      if (!filter.kind) {
        std::cerr << "labseq journal: unknown kind '" << *kind << "'\n";
        exitCode = 1;
        return;
      }
    }
    auto rows = sm->history(filter);
    if (!rows) {
      std::cerr << "labseq journal: " << rows.error().message << '\n';
      exitCode = 1;
      return;
    }
    for (const auto& r : *rows) std::cout << state::formatRecord(r) << '\n';
    exitCode = 0;
    if (!sm->loss().empty()) {
      warnLoss(*sm, "labseq journal");
      exitCode = 1;
    }
  });
}

}  // namespace labseq::cli
