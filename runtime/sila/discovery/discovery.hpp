#pragma once
// SiLA 2 server discovery (SiLA 2 Part B, "SiLA Server Discovery"): the server announces itself over
// mDNS/DNS-SD as the service `<server UUID>._sila._tcp.local.` through the Avahi daemon, with the
// TXT records version, server_name, description and, for a self-signed server, its certificate
// authority in PEM one line per record: ca0, ca1, ... (without the line breaks; a client joins
// them with "\n").
//
// Avahi's threaded poll runs the announcement on a thread of its own, so the caller's loop thread
// never waits on D-Bus. Where no Avahi daemon (or no system D-Bus) is reachable, announce()
// returns null and a warning: the server runs on without discovery.

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace labseq::sila {

struct AnnounceOptions {
  std::string serverUuid;   // the instance name; must be a UUID
  std::uint16_t port = 0;   // the bound SiLA port (not 0)
  // The address the port is bound to: a loopback one (127.x.x.x, ::1, localhost) is announced on
  // the loopback interface only, where a client can reach it; anything else on every interface.
  std::string address;
  std::string serverName;   // SiLAService's ServerName
  std::string description;  // SiLAService's ServerDescription
  std::string version;      // SiLAService's ServerVersion (what sila_python publishes as `version`)
  std::string caPem;        // the self-signed certificate (PEM); empty for an operator's certificate
  // Problems after the start (another server holds this UUID's name, the daemon went away), called
  // on Avahi's thread; may be empty.
  std::function<void(const std::string&)> onProblem;
};

// The service's TXT strings, "key=value", each at most 255 bytes (the DNS limit of one string):
// a longer name or description is cut at a UTF-8 character boundary.
std::vector<std::string> txtRecords(const AnnounceOptions& options);

// A live announcement; destroying it withdraws the service.
class Announcement {
 public:
  virtual ~Announcement() = default;
};

inline constexpr const char* kServiceType = "_sila._tcp";

// Announces the server. Returns null with `warning` saying why when it cannot (bad options, no
// Avahi daemon reachable); otherwise the announcement, registered in the background.
std::unique_ptr<Announcement> announce(const AnnounceOptions& options, std::string& warning);

}  // namespace labseq::sila
