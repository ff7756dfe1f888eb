#pragma once
// Who this SiLA 2 server is, kept beside the journal (<journal>.sila, JSON) so that it survives
// restarts: the server UUID (SiLAService.ServerUUID, the discovery's instance name, the self-signed
// certificate's) and the name SiLAService.SetServerName gave it.
#include <filesystem>
#include <string>

namespace labseq::sila {

struct ServerIdentity {
  std::string uuid;
  std::string name;
};

// A random UUID (version 4, from the system's random source), in its canonical text form.
std::string randomUuid();

// Reads `file`, or creates it with a new UUID and `defaultName` when it does not exist. False with
// `why` (naming the file) when it cannot be read, written or does not hold a UUID and a name.
bool loadOrCreateIdentity(const std::filesystem::path& file, const std::string& defaultName, ServerIdentity& out, std::string& why);

// Writes `identity` to `file` (whole or not at all: a temporary file renamed over it).
bool saveIdentity(const std::filesystem::path& file, const ServerIdentity& identity, std::string& why);

}  // namespace labseq::sila
