#include "runtime/sila/discovery/discovery.hpp"

#include <avahi-client/client.h>
#include <avahi-client/publish.h>
#include <avahi-common/error.h>
#include <avahi-common/strlst.h>
#include <avahi-common/thread-watch.h>
#include <net/if.h>

#include "runtime/sila/discovery/certificate.hpp"

namespace labseq::sila {
namespace {

constexpr std::size_t kMaxTxtString = 255;

// `key=value` cut to 255 bytes, never inside a UTF-8 sequence.
std::string txtString(const std::string& key, const std::string& value) {
  std::string s = key + "=" + value;
  if (s.size() <= kMaxTxtString) return s;
  std::size_t end = kMaxTxtString;
  while (end > key.size() + 1 && (static_cast<unsigned char>(s[end]) & 0xC0) == 0x80) --end;
  s.resize(end);
  return s;
}

bool isLoopback(const std::string& address) {
  return address == "localhost" || address == "::1" || address.rfind("127.", 0) == 0;
}

class AvahiAnnouncement final : public Announcement {
 public:
  AvahiAnnouncement(std::string serviceName, std::uint16_t port, AvahiIfIndex interface, std::vector<std::string> txt,
                    std::function<void(const std::string&)> onProblem)
      : name_(std::move(serviceName)), port_(port), interface_(interface), txt_(std::move(txt)),
        onProblem_(std::move(onProblem)) {}

  ~AvahiAnnouncement() override {
    // Stopping the poll thread first: after it, no callback runs and the client is ours to free
    // (freeing the client frees the entry group and withdraws the service).
    if (poll_) avahi_threaded_poll_stop(poll_);
    if (client_) avahi_client_free(client_);
    if (poll_) avahi_threaded_poll_free(poll_);
  }

  bool start(std::string& warning) {
    poll_ = avahi_threaded_poll_new();
    if (!poll_) {
      warning = "SiLA discovery is off: cannot create Avahi's poll thread";
      return false;
    }
    int error = 0;
    // Without AVAHI_CLIENT_NO_FAIL: an unreachable daemon fails here, now, and the caller warns.
    client_ = avahi_client_new(avahi_threaded_poll_get(poll_), AvahiClientFlags(0), &AvahiAnnouncement::onClient, this,
                               &error);
    if (!client_) {
      warning = std::string("SiLA discovery is off: no Avahi daemon reachable (") + avahi_strerror(error) +
                "); the server runs without mDNS announcement";
      return false;
    }
    if (!registerError_.empty()) {
      warning = "SiLA discovery is off: " + registerError_;
      return false;
    }
    pollRunning_ = true;  // from here on, callbacks run on the poll thread (started below)
    if (avahi_threaded_poll_start(poll_) < 0) {
      warning = "SiLA discovery is off: cannot start Avahi's poll thread";
      return false;
    }
    return true;
  }

 private:
  static void onClient(AvahiClient* client, AvahiClientState state, void* self) {
    static_cast<AvahiAnnouncement*>(self)->clientChanged(client, state);
  }
  static void onGroup(AvahiEntryGroup* group, AvahiEntryGroupState state, void* self) {
    static_cast<AvahiAnnouncement*>(self)->groupChanged(group, state);
  }

  // Runs inside avahi_client_new (before the poll thread starts) and then on the poll thread.
  void clientChanged(AvahiClient* client, AvahiClientState state) {
    switch (state) {
      case AVAHI_CLIENT_S_RUNNING:
        if (!group_) registerService(client);
        break;
      case AVAHI_CLIENT_S_COLLISION:
      case AVAHI_CLIENT_S_REGISTERING:
        // The host name changes: the records are withdrawn and published again once running.
        if (group_) avahi_entry_group_reset(group_);
        break;
      case AVAHI_CLIENT_FAILURE:
        report(std::string("SiLA discovery stopped: the Avahi daemon failed (") +
               avahi_strerror(avahi_client_errno(client)) + ")");
        break;
      case AVAHI_CLIENT_CONNECTING:
        break;
    }
  }

  void groupChanged(AvahiEntryGroup* group, AvahiEntryGroupState state) {
    if (state == AVAHI_ENTRY_GROUP_COLLISION) {
      // The instance name is the server UUID; another server announcing it is a copied identity,
      // which renaming would hide.
      report("SiLA discovery: another server on the network already announces " + name_ + "." + kServiceType +
             "; this one is not announced");
    } else if (state == AVAHI_ENTRY_GROUP_FAILURE) {
      report(std::string("SiLA discovery: announcing failed (") +
             avahi_strerror(avahi_client_errno(avahi_entry_group_get_client(group))) + ")");
    }
  }

  void registerService(AvahiClient* client) {
    group_ = avahi_entry_group_new(client, &AvahiAnnouncement::onGroup, this);
    AvahiStringList* txt = nullptr;
    // avahi_string_list_add prepends: add in reverse for the records to read ca0, ca1, ... in order.
    for (auto it = txt_.rbegin(); it != txt_.rend(); ++it) txt = avahi_string_list_add(txt, it->c_str());
    int rc = group_ ? avahi_entry_group_add_service_strlst(group_, interface_, AVAHI_PROTO_UNSPEC,
                                                           AvahiPublishFlags(0), name_.c_str(), kServiceType,
                                                           nullptr, nullptr, port_, txt)
                    : avahi_client_errno(client);
    avahi_string_list_free(txt);
    if (rc >= 0) rc = avahi_entry_group_commit(group_);
    if (rc < 0) report(std::string("cannot announce ") + name_ + "." + kServiceType + ": " + avahi_strerror(rc));
  }

  void report(const std::string& problem) {
    if (!pollRunning_) registerError_ = problem;  // still inside start(): becomes its warning
    else if (onProblem_) onProblem_(problem);
  }

  std::string name_;
  std::uint16_t port_;
  AvahiIfIndex interface_;
  std::vector<std::string> txt_;
  std::function<void(const std::string&)> onProblem_;
  AvahiThreadedPoll* poll_ = nullptr;
  AvahiClient* client_ = nullptr;
  AvahiEntryGroup* group_ = nullptr;
  std::string registerError_;
  bool pollRunning_ = false;
};

}  // namespace

std::vector<std::string> txtRecords(const AnnounceOptions& options) {
  std::vector<std::string> txt{txtString("version", options.version), txtString("server_name", options.serverName),
                               txtString("description", options.description)};
  std::size_t line = 0;
  std::size_t at = 0;
  const std::string& pem = options.caPem;
  while (at < pem.size()) {
    std::size_t end = pem.find('\n', at);
    if (end == std::string::npos) end = pem.size();
    std::string text = pem.substr(at, end - at);
    if (!text.empty() && text.back() == '\r') text.pop_back();
    if (!text.empty()) txt.push_back(txtString("ca" + std::to_string(line++), text));
    at = end + 1;
  }
  return txt;
}

std::unique_ptr<Announcement> announce(const AnnounceOptions& options, std::string& warning) {
  warning.clear();
  if (!isUuid(options.serverUuid)) {
    warning = "SiLA discovery is off: the server UUID '" + options.serverUuid + "' is not a UUID";
    return nullptr;
  }
  if (options.port == 0) {
    warning = "SiLA discovery is off: no port to announce (announce after the port is bound)";
    return nullptr;
  }
  AvahiIfIndex interface = AVAHI_IF_UNSPEC;
  if (isLoopback(options.address)) {
    unsigned index = ::if_nametoindex("lo");
    if (index == 0) {
      warning = "SiLA discovery is off: the server listens on " + options.address + " and there is no loopback interface 'lo'";
      return nullptr;
    }
    interface = static_cast<AvahiIfIndex>(index);
  }
  auto announcement = std::make_unique<AvahiAnnouncement>(options.serverUuid, options.port, interface,
                                                          txtRecords(options), options.onProblem);
  if (!announcement->start(warning)) return nullptr;
  return announcement;
}

}  // namespace labseq::sila
