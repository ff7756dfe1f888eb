#include "devices/lab/robot_setup.hpp"

#include <nlohmann/json.hpp>
#include <system_error>

#include "builtins/standard.hpp"
#include "runtime/database.hpp"
#include "runtime/journaled_gate.hpp"
#include "runtime/labseq.hpp"
#include "runtime/state/journal.hpp"
#include "runtime/state/record.hpp"

namespace labseq::lab {

Result<> applyRobotFile(const robot::RobotFile& file, LabOptions& options) {
  options.backends = file.backends;
  options.robotFile = file.origin;
  if (!file.mapFile.empty()) options.mapFile = file.mapFile;
  if (!file.modelDir.empty()) options.modelDir = file.modelDir;
  if (!file.inventoryFile.empty()) return applyInventory(file.inventoryFile, options);
  return {};
}

Result<> applyRobotFile(const std::string& path, LabOptions& options) {
  auto file = robot::RobotFile::load(path);
  if (!file) return file.error();
  return applyRobotFile(*file, options);
}

Result<> applyInventory(const std::string& path, LabOptions& options) {
  auto inv = Inventory::load(path);
  if (!inv) return inv.error();
  options.inventory = std::move(*inv);
  options.held.reset();
  return {};
}

namespace {

// The record's value as the robot's inventory: every part checked, nothing taken on trust.
Result<JournalInventory> parseRecord(const state::Record& rec, const std::string& journal) {
  const std::string origin = "journal " + journal + " record seq " + std::to_string(rec.seq);
  auto bad = [&](const std::string& why) {
    return Error{ErrorCode::Corrupt, "journal " + journal + ": the last inventory record (seq " + std::to_string(rec.seq) + ", " + state::isoTime(rec.timeNs) +
                                         ") is not the robot's inventory: " + why +
                                         "; nothing was started: say what the lab holds with --inventory FILE (docs/robot.md)"};
  };
  nlohmann::json doc;
  try {
    doc = nlohmann::json::parse(rec.value);
  } catch (const nlohmann::json::parse_error& e) {
    return bad(std::string("not JSON: ") + e.what());
  }
  if (!doc.is_object()) return bad("it is " + std::string(doc.type_name()) + ", not an object {\"inventory\": ..., \"gripper\": ...}");
  for (const auto& [key, value] : doc.items())
    if (key != "inventory" && key != "gripper") return bad("unknown key '" + key + "' (known: gripper, inventory)");
  if (!doc.contains("inventory")) return bad("it has no \"inventory\"");
  if (!doc.contains("gripper")) return bad("it has no \"gripper\" (the tube held, or null)");
  // The inventory parser's errors begin with "inventory <origin>: ", which the line says already.
  auto parser = [&](const Error& e, const std::string& part) {
    std::string why = e.message;
    if (const std::string own = "inventory " + origin + ": "; why.rfind(own, 0) == 0) why.erase(0, own.size());
    return bad(part + why);
  };
  JournalInventory out;
  out.seq = rec.seq;
  out.timeNs = rec.timeNs;
  auto inv = Inventory::parse(doc["inventory"].dump(), origin);
  if (!inv) return parser(inv.error(), "inventory.");
  out.inventory = std::move(*inv);
  if (!doc["gripper"].is_null()) {
    auto held = Inventory::parseTube(doc["gripper"].dump(), origin, "gripper");
    if (!held) return parser(held.error(), "");
    // A barcode names one tube: the held tube's code must not stand in a place too.
    if (!held->barcode.empty())
      for (const auto& [name, dev] : out.inventory.devices) {
        if (dev.fill && dev.fill->barcode == held->barcode) return bad("the gripper's tube \"" + held->barcode + "\" is also the fill of devices." + name);
        for (const auto& [place, t] : dev.places)
          if (t.barcode == held->barcode)
            return bad("the gripper's tube \"" + held->barcode + "\" also stands in devices." + name + ".places." + place);
      }
    out.held = std::move(*held);
  }
  return out;
}

// The journal's schema from the scripts' attribute declarations, as the host takes it; none when
// the scripts do not check (the host then refuses to open, with the diagnostics).
std::optional<state::Schema> scriptSchema(const std::vector<std::string>& roots) {
  vm::BuiltinTable table;
  builtins::registerStandard(table, nullptr);
  Database db(roots, table, ChangeDetection::StatEveryFile);
  db.refresh();
  if (!db.lastGood()) return std::nullopt;
  auto schema = schemaOf(*db.lastGood());
  if (!schema) return std::nullopt;
  return std::move(*schema);
}

}  // namespace

std::string JournalInventory::describe() const { return "the journal (record seq " + std::to_string(seq) + ", " + state::isoTime(timeNs) + ")"; }

Result<std::optional<JournalInventory>> lastJournalInventory(const std::filesystem::path& journal, const state::Schema& schema) {
  auto j = state::Journal::open(journal, schema, state::Access::ReadOnly);
  if (!j) return j.error();
  // The latest sample records first (every start and every grip journals one, so it is nearly
  // always among them); all of them only if it is not (the history has no key filter).
  state::HistoryFilter filter;
  filter.kind = state::RecordKind::Sample;
  std::vector<state::Record> history;
  const state::Record* last = nullptr;
  for (const int64_t limit : {int64_t{1024}, int64_t{-1}}) {
    filter.limit = limit;
    auto page = j->history(filter);
    if (!page) return page.error();
    history = std::move(*page);
    for (const state::Record& rec : history)
      if (rec.key == Runtime::kInventoryKey) last = &rec;
    if (last || static_cast<int64_t>(history.size()) < limit) break;
  }
  if (!last) return std::optional<JournalInventory>{};
  auto parsed = parseRecord(*last, journal.string());
  if (!parsed) return parsed.error();
  return std::optional<JournalInventory>{std::move(*parsed)};
}

namespace {
std::string fallback(const LabOptions& options) {
  return options.inventory ? "the robot file's inventory " + options.inventory->origin : std::string("the built-in inventory");
}
}  // namespace

Result<std::string> chooseInventory(const InventorySources& sources, LabOptions& options) {
  if (!sources.inventoryFile.empty()) {
    if (auto st = applyInventory(sources.inventoryFile, options); !st) return st.error();
    return sources.inventoryFile;
  }
  std::error_code ec;
  if (!sources.freshJournal && std::filesystem::exists(std::filesystem::symlink_status(sources.journal, ec))) {
    std::optional<state::Schema> schema = scriptSchema(sources.roots);
    if (!schema) return fallback(options);
    auto last = lastJournalInventory(sources.journal, *schema);
    if (!last) return last.error();
    if (*last) {
      options.inventory = std::move((*last)->inventory);
      options.held = std::move((*last)->held);
      return (*last)->describe();
    }
  }
  return fallback(options);
}

}  // namespace labseq::lab
