// The lab's inventory (docs/robot.md): from the technician's file to the simulated lab, the
// robot's own copy, selectslot, the journal and the report.
#include <doctest/doctest.h>

#include <string>

#include "devices/lab/inventory.hpp"
#include "devices/lab/world.hpp"

using namespace labseq::lab;

namespace {

// Today's lab (the built-in inventory) written as a file, with the labels' codes given and two
// earlier samples in the freezer.
const char* kLab = R"({
  "format": 1,
  "comment": "the cell-culture lab, Monday morning",
  "devices": {
    "storage":        {"fill": {"type": "nunc"}},
    "cedexstorage":   {"fill": {"type": "cedex"}},
    "barcodestorage": {"places": {"slot1": {"barcode": "BC777001"}, "slot2": {"barcode": "BC777002"}},
                       "fill": {"type": "nunc", "barcode": true}},
    "freezer":        {"places": {"slot1": {"barcode": "BC100001", "contents": "supernatant"},
                                  "slot2": {"barcode": "BC100002", "contents": "supernatant"}}},
    "cedex":          {"places": {"disk": {"type": "cedex", "contents": "used"}}}
  }
})";

Inventory parsed(const std::string& text) {
  auto inv = Inventory::parse(text, "lab.json");
  REQUIRE_MESSAGE(inv.ok(), (inv.ok() ? "" : inv.error().message));
  return *inv;
}

std::string parseError(const std::string& text) {
  auto inv = Inventory::parse(text, "lab.json");
  REQUIRE_FALSE(inv.ok());
  return inv.error().message;
}

struct Run {
  std::unique_ptr<World> world;
  RunResult result;
};

Run dryRun(const Inventory& inv, const std::string& fn = "SampleManagement") {
  LabOptions o;
  o.inventory = inv;
  Run r;
  r.world = std::make_unique<World>(o);
  std::string why;
  REQUIRE_MESSAGE(r.world->load(why), why);
  r.result = r.world->run(fn);
  return r;
}

}  // namespace

TEST_CASE("an inventory file reads racks, places, fills and declared-empty devices") {
  const Inventory inv = parsed(kLab);
  CHECK(inv.origin == "lab.json");
  REQUIRE(inv.devices.count("freezer") == 1);
  const InventoryDevice& f = inv.devices.at("freezer");
  REQUIRE(f.places.count("slot2") == 1);
  CHECK(f.places.at("slot2").labelled);
  CHECK(f.places.at("slot2").barcode == "BC100002");
  CHECK(f.places.at("slot2").contents == "supernatant");
  CHECK(inv.devices.at("cedexstorage").fill->cedex);
  CHECK(inv.devices.at("barcodestorage").fill->labelled);
  CHECK(inv.devices.at("barcodestorage").fill->barcode.empty());
  CHECK(parsed(R"({"format": 1, "devices": {"storage": {"empty": true}}})").devices.at("storage").declaredEmpty);
}

TEST_CASE("a bad inventory file is refused with the file, the entry and why") {
  CHECK(parseError("{\"format\": 1, \"devices\": {").find("inventory lab.json: not JSON") == 0);
  CHECK(parseError(R"({"format": 2, "devices": {}})").find("inventory lab.json: format: must be 1") == 0);
  CHECK(parseError(R"({"format": 1})").find("devices: missing") != std::string::npos);
  const std::string typo = parseError(R"({"format": 1, "devices": {"storage": {"emtpy": true}}})");
  CHECK(typo.find("devices.storage: unknown key 'emtpy' (known: comment, empty, fill, places)") != std::string::npos);
  const std::string type = parseError(R"({"format": 1, "devices": {"freezer": {"places": {"slot1": {"type": "falcon"}}}}})");
  CHECK(type.find("devices.freezer.places.slot1.type: is \"falcon\"; a tube is \"nunc\" or \"cedex\"") != std::string::npos);
  CHECK(parseError(R"({"format": 1, "devices": {"storage": {"empty": true, "fill": {}}}})").find("declared empty but also given tubes") !=
        std::string::npos);
  CHECK(parseError(R"({"format": 1, "devices": {"storage": {"fill": {"barcode": 42}}}})").find("devices.storage.fill.barcode: is 42") !=
        std::string::npos);
}

TEST_CASE("a barcode given twice is refused when the inventory is loaded, naming both places and the code") {
  // two places of two devices
  const std::string two = parseError(R"({"format": 1, "devices": {
      "barcodestorage": {"places": {"slot1": {"barcode": "BC777001"}}},
      "freezer": {"places": {"slot1": {"barcode": "BC100001"}, "slot3": {"barcode": "BC777001", "contents": "supernatant"}}}}})");
  CHECK(two == "inventory lab.json: devices.freezer.places.slot3.barcode: \"BC777001\" is also the barcode of "
               "devices.barcodestorage.places.slot1 (a barcode names one tube; give each tube its own)");
  // two places of one device
  const std::string one = parseError(R"({"format": 1, "devices": {"freezer": {"places": {"slot1": {"barcode": "BC1"}, "slot2": {"barcode": "BC1"}}}}})");
  CHECK(one.find("devices.freezer.places.slot2.barcode: \"BC1\" is also the barcode of devices.freezer.places.slot1") != std::string::npos);
  // a fill's code and a place's
  const std::string fill = parseError(R"({"format": 1, "devices": {"storage": {"fill": {"barcode": "BC9"}},
      "freezer": {"places": {"slot4": {"barcode": "BC9"}}}}})");
  CHECK(fill.find("devices.storage.fill.barcode: \"BC9\" is also the barcode of devices.freezer.places.slot4") != std::string::npos);
  // labelled tubes whose codes the lab makes up, and distinct codes, are fine
  CHECK(parsed(R"({"format": 1, "devices": {"storage": {"fill": {"barcode": true}}, "freezer": {"places": {"slot1": {"barcode": "A"}, "slot2": {"barcode": "B"}}}}})")
            .devices.size() == 2);
}

TEST_CASE("when the lab is stocked, a fill's code on more than one place, or a made-up code the file also gives, is refused") {
  std::string why;
  LabOptions o;
  o.inventory = parsed(R"({"format": 1, "devices": {"storage": {"places": {"slot1": {}}, "fill": {"barcode": "BC5"}}}})");
  World w(o);
  CHECK_FALSE(w.load(why));
  CHECK(why == "inventory lab.json: devices.storage.fill.barcode: \"BC5\" would label the tubes of storage slot2 and storage slot3 "
               "(a barcode names one tube; give each place its own)");
  // one place left for the fill: its code names one tube
  LabOptions p;
  p.inventory = parsed(R"({"format": 1, "devices": {"freezer": {"places": {"slot1": {}, "slot2": {}, "slot3": {}}, "fill": {"barcode": "BC5"}}}})");
  World w2(p);
  CHECK_MESSAGE(w2.load(why), why);
  // the lab makes up BC<6 digits> for "barcode": true (seed 1: BC001001, BC001002, ...)
  LabOptions q;
  q.inventory = parsed(R"({"format": 1, "devices": {"barcodestorage": {"fill": {"barcode": true}},
      "freezer": {"places": {"slot1": {"barcode": "BC001001"}}}}})");
  World w3(q);
  CHECK_FALSE(w3.load(why));
  CHECK(why.find("barcode \"BC001001\" is on two tubes (") != std::string::npos);
  CHECK(why.find("barcodestorage slot1") != std::string::npos);
  CHECK(why.find("freezer slot1") != std::string::npos);
}

TEST_CASE("an inventory that names what the scripts do not have is refused when the lab is set up") {
  LabOptions o;
  o.inventory = parsed(R"({"format": 1, "devices": {"incubator": {"empty": true}}})");
  World w(o);
  std::string why;
  CHECK_FALSE(w.load(why));
  CHECK(why.find("inventory lab.json: device 'incubator' is not a device of the scripts") != std::string::npos);
  LabOptions p;
  p.inventory = parsed(R"({"format": 1, "devices": {"freezer": {"places": {"slot9": {}}}}})");
  World w2(p);
  CHECK_FALSE(w2.load(why));
  CHECK(why.find("device 'freezer' has no place 'slot9' (its places: slot1, slot2, slot3, slot4)") != std::string::npos);
}

TEST_CASE("the lab runs from the inventory file; the freezer's free place comes from it; the journal keeps it current") {
  Run r = dryRun(parsed(kLab));
  INFO(r.result.error, " at ", r.result.where);
  REQUIRE(r.result.ok);
  const SimRobot& robot = r.world->robot();
  // slots 1 and 2 of the freezer are full by the file: the new sample goes to slot 3
  CHECK(robot.sample().fridgePlace == "freezer slot3");
  // the supernatant tube came from the barcode rack, whose first slots the file labelled
  CHECK(robot.sample().supernatantTube.rfind("BC777", 0) == 0);
  // the robot's inventory followed every grip and release: it agrees with the lab at the end
  CHECK(robot.inventoryRevision() > 0);
  CHECK(robot.inventoryReport().find("0 places differ from the lab (lab.json)") != std::string::npos);
  const std::string now = robot.inventoryJson();
  CHECK(now.find("\"slot3\":{\"barcode\":\"" + robot.sample().supernatantTube + "\",\"contents\":\"supernatant\"") != std::string::npos);
  CHECK(robot.inventoryAtStart().find(R"("freezer":{"places":{"slot1":{"barcode":"BC100001","contents":"supernatant","type":"nunc"},)"
                                      R"("slot2":{"barcode":"BC100002","contents":"supernatant","type":"nunc"}}})") != std::string::npos);
  // the journal's last inventory record is the robot's inventory now
  labseq::state::HistoryFilter filter;
  filter.kind = labseq::state::RecordKind::Sample;
  filter.limit = -1;
  auto history = r.world->runtime().stateMachine().history(filter);
  REQUIRE(history.ok());
  std::string last;
  for (const auto& rec : *history)
    if (rec.key == labseq::Runtime::kInventoryKey) last = rec.value;
  CHECK(last == now);
}

TEST_CASE("a rack declared empty makes selectslot FULL fail, naming the device, and the robot stops") {
  const std::string file = R"({"format": 1, "devices": {"storage": {"empty": true}}})";
  Run r = dryRun(parsed(file));
  INFO(r.result.error, " at ", r.result.where);
  CHECK_FALSE(r.result.ok);
  CHECK(r.result.error.find("selectslot storage FULL: storage holds no tube by the inventory (lab.json), which declares it empty") !=
        std::string::npos);
  CHECK(r.result.where.find("PickTubeStorage") != std::string::npos);
  CHECK(r.world->robot().brakesOn());
  CHECK_FALSE(r.world->robot().platformMoving());
}

TEST_CASE("a barcode rack of unlabelled tubes: the scanner reads nothing, the robot turns the tube through every orientation and stops") {
  // The inventory says the barcode rack's tubes carry no label: the robot cannot know that, and
  // asks its barcode backend until it gives up; the lab's events say what the window showed.
  const std::string file = R"({"format": 1, "devices": {"storage": {"fill": {}}, "cedexstorage": {"fill": {"type": "cedex"}},
                                "barcodestorage": {"fill": {"type": "nunc"}}}})";
  Run r = dryRun(parsed(file));
  INFO(r.result.error, " at ", r.result.where);
  CHECK_FALSE(r.result.ok);
  CHECK(r.result.error.find("readbarcode scanner: no barcode read in 24 tries") != std::string::npos);
  CHECK(r.result.where.find("HoldTubeScanner") != std::string::npos);
  bool told = false;
  for (const auto& e : r.world->robot().events()) told = told || e.find("scanner gave up: tube NU") != std::string::npos;
  CHECK(told);
  CHECK(r.world->robot().scans().empty());
  CHECK(r.world->robot().brakesOn());
}
