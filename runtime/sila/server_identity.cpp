#include "runtime/sila/server_identity.hpp"

#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>
#include <sstream>

#include "runtime/sila/discovery/certificate.hpp"  // isUuid

namespace labseq::sila {

std::string randomUuid() {
  std::random_device rd;  // getrandom(2) on Linux
  unsigned char b[16];
  for (int i = 0; i < 16; i += 4) {
    const uint32_t r = rd();
    for (int k = 0; k < 4; ++k) b[i + k] = static_cast<unsigned char>(r >> (8 * k));
  }
  b[6] = static_cast<unsigned char>((b[6] & 0x0f) | 0x40);  // version 4
  b[8] = static_cast<unsigned char>((b[8] & 0x3f) | 0x80);  // RFC 4122 variant
  char out[37];
  std::snprintf(out, sizeof out, "%02x%02x%02x%02x-%02x%02x-%02x%02x-%02x%02x-%02x%02x%02x%02x%02x%02x", b[0], b[1], b[2], b[3], b[4], b[5],
                b[6], b[7], b[8], b[9], b[10], b[11], b[12], b[13], b[14], b[15]);
  return out;
}

bool saveIdentity(const std::filesystem::path& file, const ServerIdentity& identity, std::string& why) {
  const std::filesystem::path tmp = file.string() + ".tmp";
  {
    std::ofstream out(tmp, std::ios::trunc);
    out << nlohmann::json{{"uuid", identity.uuid}, {"name", identity.name}}.dump(2) << "\n";
    if (!out.flush()) {
      why = "cannot write the SiLA server identity '" + tmp.string() + "'";
      return false;
    }
  }
  std::error_code ec;
  std::filesystem::rename(tmp, file, ec);
  if (ec) {
    why = "cannot write the SiLA server identity '" + file.string() + "': " + ec.message();
    return false;
  }
  return true;
}

bool loadOrCreateIdentity(const std::filesystem::path& file, const std::string& defaultName, ServerIdentity& out, std::string& why) {
  std::error_code ec;
  if (!std::filesystem::exists(file, ec)) {
    out = {randomUuid(), defaultName};
    return saveIdentity(file, out, why);
  }
  std::ifstream in(file);
  std::stringstream text;
  text << in.rdbuf();
  auto j = nlohmann::json::parse(text.str(), nullptr, false);
  if (!in || j.is_discarded() || !j.is_object() || !j.value("uuid", nlohmann::json()).is_string() || !j.value("name", nlohmann::json()).is_string()) {
    why = "the SiLA server identity '" + file.string() + "' is not a JSON object with the strings \"uuid\" and \"name\"";
    return false;
  }
  out = {j["uuid"].get<std::string>(), j["name"].get<std::string>()};
  if (!isUuid(out.uuid)) {
    why = "the SiLA server identity '" + file.string() + "': \"" + out.uuid.substr(0, 40) + "\" is not a UUID (8-4-4-4-12 hex digits)";
    return false;
  }
  return true;
}

}  // namespace labseq::sila
