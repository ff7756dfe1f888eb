#pragma once
// The lab's inventory (docs/robot.md, "The inventory"): which places of which devices hold which
// tubes, as the technician writes it in a JSON file. The simulated lab is stocked from it; the
// robot keeps its own copy current as it grips and puts tubes (the dry run journals it as the
// sample record "inventory"), and `selectslot` answers from it where no camera looks (the
// freezer's places under the lid) and refuses FULL on a device it holds no tube in.
#include <map>
#include <optional>
#include <string>
#include <string_view>

#include "devices/common/result.hpp"

namespace labseq::lab {

struct InventoryTube {
  bool cedex = false;    // "type": "nunc" (the default) or "cedex"
  bool labelled = false; // "barcode": true (a label with a code the lab makes up) or "CODE"
  std::string barcode;   // the label's code when the file gives one
  std::string contents;  // "" (empty), "sample", "supernatant", "used", ...
};

struct InventoryDevice {
  bool declaredEmpty = false;                   // "empty": true
  std::optional<InventoryTube> fill;            // "fill": every place holds such a tube
  std::map<std::string, InventoryTube> places;  // "places": place name -> the tube standing there
};

struct Inventory {
  std::string origin;  // the file, for messages
  std::map<std::string, InventoryDevice> devices;

  // The text of an inventory file; every error names the origin, the entry and why.
  static Result<Inventory> parse(std::string_view text, const std::string& origin);
  static Result<Inventory> load(const std::string& path);
  // One tube's JSON text (as in a place), with the same checks; errors name the origin and `where`.
  static Result<InventoryTube> parseTube(std::string_view text, const std::string& origin, const std::string& where);
};

}  // namespace labseq::lab
