#include "devices/lab/inventory.hpp"

#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

namespace labseq::lab {

namespace {

using nlohmann::json;

Error bad(const std::string& origin, const std::string& where, const std::string& why) {
  return Error{ErrorCode::Invalid, "inventory " + origin + ": " + where + ": " + why};
}

// Refuses keys a technician may have misspelt: an ignored "emtpy" would stock a rack.
Result<> onlyKeys(const json& j, std::initializer_list<const char*> known, const std::string& origin, const std::string& where) {
  for (const auto& [key, value] : j.items()) {
    bool ok = false;
    for (const char* k : known) ok = ok || key == k;
    if (ok) continue;
    std::string list;
    for (const char* k : known) list += std::string(list.empty() ? "" : ", ") + k;
    return bad(origin, where, "unknown key '" + key + "' (known: " + list + ")");
  }
  return {};
}

Result<InventoryTube> readTube(const json& j, const std::string& origin, const std::string& where) {
  if (!j.is_object()) return bad(origin, where, "a tube is an object like {\"type\": \"nunc\", \"barcode\": \"BC0042\", \"contents\": \"supernatant\"}");
  if (auto st = onlyKeys(j, {"type", "barcode", "contents"}, origin, where); !st) return st.error();
  InventoryTube t;
  if (j.contains("type")) {
    const json& type = j["type"];
    if (!type.is_string() || (type != "nunc" && type != "cedex"))
      return bad(origin, where + ".type", "is " + type.dump() + "; a tube is \"nunc\" or \"cedex\"");
    t.cedex = type == "cedex";
  }
  if (j.contains("barcode")) {
    const json& b = j["barcode"];
    if (b.is_boolean()) {
      t.labelled = b.get<bool>();
    } else if (b.is_string() && !b.get<std::string>().empty()) {
      t.labelled = true;
      t.barcode = b.get<std::string>();
    } else {
      return bad(origin, where + ".barcode", "is " + b.dump() + "; give the label's code (\"BC0042\"), true (labelled) or false");
    }
  }
  if (j.contains("contents")) {
    if (!j["contents"].is_string()) return bad(origin, where + ".contents", "is " + j["contents"].dump() + "; give text (\"\" for empty)");
    t.contents = j["contents"].get<std::string>();
  }
  return t;
}

}  // namespace

Result<Inventory> Inventory::parse(std::string_view text, const std::string& origin) {
  json doc;
  try {
    doc = json::parse(text);
  } catch (const json::parse_error& e) {
    return Error{ErrorCode::Invalid, "inventory " + origin + ": not JSON: " + e.what()};
  }
  if (!doc.is_object()) return bad(origin, "top level", "an inventory is an object {\"format\": 1, \"devices\": {...}}");
  if (auto st = onlyKeys(doc, {"format", "comment", "devices"}, origin, "top level"); !st) return st.error();
  if (!doc.contains("format") || doc["format"] != 1) return bad(origin, "format", "must be 1 (this labseq reads inventory format 1)");
  if (!doc.contains("devices") || !doc["devices"].is_object()) return bad(origin, "devices", "missing: an object of device name -> what it holds");
  Inventory inv;
  inv.origin = origin;
  // A barcode names one tube: the code given twice would make the scanner's reading ambiguous.
  std::map<std::string, std::string> codes;  // code -> where it was given first
  auto unique = [&](const InventoryTube& t, const std::string& where) -> Result<> {
    if (t.barcode.empty()) return {};
    const auto [it, fresh] = codes.emplace(t.barcode, where);
    if (fresh) return {};
    return bad(origin, where + ".barcode", "\"" + t.barcode + "\" is also the barcode of " + it->second +
                                               " (a barcode names one tube; give each tube its own)");
  };
  for (const auto& [name, entry] : doc["devices"].items()) {
    const std::string where = "devices." + name;
    if (!entry.is_object()) return bad(origin, where, "a device's entry is an object with \"empty\", \"fill\" or \"places\"");
    if (auto st = onlyKeys(entry, {"comment", "empty", "fill", "places"}, origin, where); !st) return st.error();
    InventoryDevice d;
    if (entry.contains("empty")) {
      if (!entry["empty"].is_boolean()) return bad(origin, where + ".empty", "is " + entry["empty"].dump() + "; true or false");
      d.declaredEmpty = entry["empty"].get<bool>();
    }
    if (entry.contains("fill")) {
      auto t = readTube(entry["fill"], origin, where + ".fill");
      if (!t) return t.error();
      if (auto st = unique(*t, where + ".fill"); !st) return st.error();
      d.fill = *t;
    }
    if (entry.contains("places")) {
      if (!entry["places"].is_object()) return bad(origin, where + ".places", "an object of place name -> tube");
      for (const auto& [place, tube] : entry["places"].items()) {
        auto t = readTube(tube, origin, where + ".places." + place);
        if (!t) return t.error();
        if (auto st = unique(*t, where + ".places." + place); !st) return st.error();
        d.places[place] = *t;
      }
    }
    if (d.declaredEmpty && (d.fill || !d.places.empty())) return bad(origin, where, "declared empty but also given tubes (\"fill\" or \"places\")");
    inv.devices[name] = std::move(d);
  }
  return inv;
}

Result<InventoryTube> Inventory::parseTube(std::string_view text, const std::string& origin, const std::string& where) {
  json doc;
  try {
    doc = json::parse(text);
  } catch (const json::parse_error& e) {
    return Error{ErrorCode::Invalid, "inventory " + origin + ": " + where + ": not JSON: " + e.what()};
  }
  return readTube(doc, origin, where);
}

Result<Inventory> Inventory::load(const std::string& path) {
  std::ifstream in(path);
  if (!in) return Error{ErrorCode::NotFound, "inventory " + path + ": cannot read the file"};
  std::ostringstream text;
  text << in.rdbuf();
  return parse(text.str(), path);
}

}  // namespace labseq::lab
