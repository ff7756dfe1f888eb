// lab::lastJournalInventory and lab::chooseInventory (devices/lab/robot_setup.hpp): which inventory
// a local lab starts from, and the journal's last inventory record read with the file's checks.
#include <doctest/doctest.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <unistd.h>

#include "devices/lab/robot_setup.hpp"
#include "runtime/state/state_machine.hpp"
#include "test/devices/lab/script_schema.hpp"

using namespace labseq;

namespace {

using test::scriptSchema;

struct Journal {
  std::filesystem::path dir, path;
  state::Schema schema = scriptSchema();
  explicit Journal(const std::string& name) {
    dir = std::filesystem::temp_directory_path() / ("labseq-journal-inventory-" + name + "-" + std::to_string(::getpid()));
    std::filesystem::remove_all(dir);
    std::filesystem::create_directories(dir);
    path = dir / "lab.journal";
    auto sm = state::StateMachine::create(path, schema);
    REQUIRE_MESSAGE(sm.ok(), sm.error().message);
  }
  ~Journal() { std::filesystem::remove_all(dir); }
  // Appends sample records (key, value), in one batch of commits written behind.
  void append(const std::vector<std::pair<std::string, std::string>>& records) {
    auto sm = state::StateMachine::open(path, schema);
    REQUIRE_MESSAGE(sm.ok(), sm.error().message);
    sm->writeBehind();
    for (const auto& [key, value] : records) REQUIRE(sm->recordSample(key, value).ok());
    REQUIRE(sm->waitFlushed().ok());
  }
};

const std::string kFirst = R"({"inventory": {"format": 1, "devices": {"storage": {"places": {"slot1": {}}}}}, "gripper": null})";
const std::string kSecond =
    R"({"inventory": {"format": 1, "devices": {"storage": {"empty": true}, "freezer": {"places": {"slot2": {"barcode": "BC1", "contents": "supernatant"}}}}},)"
    R"( "gripper": {"type": "cedex", "contents": "used"}})";

}  // namespace

TEST_CASE("the last inventory record wins, found behind many other sample records; none: nullopt") {
  Journal j("last");
  auto none = lab::lastJournalInventory(j.path, j.schema);
  REQUIRE(none.ok());
  CHECK_FALSE(none->has_value());
  std::vector<std::pair<std::string, std::string>> records = {{"inventory", kFirst}, {"inventory", kSecond}};
  for (int i = 0; i < 1100; ++i) records.emplace_back("host.message", R"({"text": "x"})");  // more than one page
  j.append(records);
  auto last = lab::lastJournalInventory(j.path, j.schema);
  REQUIRE_MESSAGE(last.ok(), last.error().message);
  REQUIRE(last->has_value());
  const lab::JournalInventory& got = **last;
  CHECK(got.inventory.devices.at("storage").declaredEmpty);
  CHECK(got.inventory.devices.at("freezer").places.at("slot2").barcode == "BC1");
  CHECK(got.inventory.origin == "journal " + j.path.string() + " record seq " + std::to_string(got.seq));
  REQUIRE(got.held.has_value());
  CHECK(got.held->cedex);
  CHECK(got.held->contents == "used");
  CHECK(got.describe().rfind("the journal (record seq " + std::to_string(got.seq) + ", 20", 0) == 0);
}

TEST_CASE("chooseInventory: --inventory FILE, else an existing journal's record, else the robot file's or the built-in one") {
  Journal j("choose");
  j.append({{"inventory", kSecond}});
  lab::InventorySources s{"", j.path, false, {"scripts", "stdlib"}};
  lab::LabOptions fromJournal;
  auto said = lab::chooseInventory(s, fromJournal);
  REQUIRE_MESSAGE(said.ok(), said.error().message);
  CHECK(said->rfind("the journal (record seq ", 0) == 0);
  REQUIRE(fromJournal.inventory);
  CHECK(fromJournal.held);

  const std::string file = (j.dir / "today.json").string();
  std::ofstream(file) << R"({"format": 1, "devices": {"storage": {"fill": {}}}})";
  s.inventoryFile = file;
  lab::LabOptions fromFile;
  fromFile.held = lab::InventoryTube{};  // the file says what the lab holds: nothing in the gripper
  said = lab::chooseInventory(s, fromFile);
  REQUIRE(said.ok());
  CHECK(*said == file);
  REQUIRE(fromFile.inventory);
  CHECK(fromFile.inventory->devices.at("storage").fill.has_value());
  CHECK_FALSE(fromFile.held);

  s.inventoryFile.clear();
  s.freshJournal = true;  // a journal the host creates (the REPL's): nothing to restart from
  lab::LabOptions fresh;
  said = lab::chooseInventory(s, fresh);
  REQUIRE(said.ok());
  CHECK(*said == "the built-in inventory");
  CHECK_FALSE(fresh.inventory);
}

TEST_CASE("a last record that is not an inventory is refused naming the journal, the seq and why") {
  const std::vector<std::pair<std::string, std::string>> cases = {
      {R"([1, 2])", "it is array, not an object"},
      {R"({"gripper": null})", "it has no \"inventory\""},
      {R"({"inventory": {"format": 1, "devices": {}}})", "it has no \"gripper\""},
      {R"({"inventory": {"format": 2, "devices": {}}, "gripper": null})", "inventory.format: must be 1"},
      {R"({"inventory": {"format": 1, "devices": {}}, "gripper": null, "extra": 1})", "unknown key 'extra' (known: gripper, inventory)"},
      {R"({"inventory": {"format": 1, "devices": {}}, "gripper": {"type": "glass"}})", "gripper.type: is \"glass\"; a tube is \"nunc\" or \"cedex\""},
      {R"({"inventory": {"format": 1, "devices": {"freezer": {"places": {"slot1": {"barcode": "BC7"}}}}}, "gripper": {"barcode": "BC7"}})",
       "the gripper's tube \"BC7\" also stands in devices.freezer.places.slot1"},
  };
  for (const auto& [value, why] : cases) {
    Journal j("bad");
    j.append({{"inventory", kFirst}, {"inventory", value}});  // an earlier good one does not help
    auto last = lab::lastJournalInventory(j.path, j.schema);
    REQUIRE_FALSE(last.ok());
    const std::string& msg = last.error().message;
    INFO(msg);
    CHECK(msg.find("journal " + j.path.string() + ": the last inventory record (seq ") == 0);
    CHECK(msg.find("is not the robot's inventory: " + why) != std::string::npos);
    CHECK(msg.find("--inventory FILE") != std::string::npos);
  }
}
