// SiLA discovery: the TXT records Part B names, the announcement seen by avahi-browse (a client
// that knows only mDNS/DNS-SD) and withdrawn again, a second server with the same UUID refused, and
// no reachable Avahi daemon -> no announcement and a warning. Where no daemon runs at all (a machine
// where .ci/test could not start one) the daemon cases are skipped loudly: exit code 77, registered
// with SKIP_RETURN_CODE.
#define DOCTEST_CONFIG_IMPLEMENT
#include <doctest/doctest.h>

#include <array>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <mutex>
#include <sstream>
#include <thread>

#include "runtime/sila/discovery/certificate.hpp"
#include "runtime/sila/discovery/discovery.hpp"
#include "test/sila/tmp_dir.hpp"

using namespace labseq::sila;

namespace {

constexpr int kSkipped = 77;
bool daemonMissing = false;

AnnounceOptions options(const std::string& uuid, std::uint16_t port) {
  AnnounceOptions o;
  o.serverUuid = uuid;
  o.port = port;
  o.serverName = "labseq robot";
  o.description = "mobile lab robot, simulated lab";
  o.version = "0.1.0";
  return o;
}

std::string run(const std::string& command) {
  std::string out;
  FILE* pipe = ::popen(command.c_str(), "r");
  if (!pipe) return out;
  std::array<char, 4096> buf{};
  std::size_t n;
  while ((n = std::fread(buf.data(), 1, buf.size(), pipe)) > 0) out.append(buf.data(), n);
  ::pclose(pipe);
  return out;
}

// One resolved service as avahi-browse -p prints it: =;IF;PROTO;NAME;TYPE;DOMAIN;HOST;ADDRESS;PORT;"txt" "txt"...
struct Resolved {
  std::string port;
  std::vector<std::string> txt;
  std::vector<std::string> interfaces;  // where it was seen
};

std::vector<std::string> splitFields(const std::string& line, std::size_t count) {
  std::vector<std::string> fields;
  std::size_t at = 0;
  while (fields.size() + 1 < count) {
    std::size_t semi = line.find(';', at);
    if (semi == std::string::npos) break;
    fields.push_back(line.substr(at, semi - at));
    at = semi + 1;
  }
  fields.push_back(line.substr(at));
  return fields;
}

std::vector<std::string> txtStrings(const std::string& field) {
  std::vector<std::string> out;
  std::size_t at = 0;
  while ((at = field.find('"', at)) != std::string::npos) {
    std::size_t end = field.find('"', at + 1);
    if (end == std::string::npos) break;
    out.push_back(field.substr(at + 1, end - at - 1));
    at = end + 1;
  }
  return out;
}

// The service `uuid` as avahi-browse resolves it, polled for up to `seconds`; `present`
// false waits for it to be gone instead.
bool browse(const std::string& uuid, bool present, Resolved& found, int seconds = 8) {
  auto until = std::chrono::steady_clock::now() + std::chrono::seconds(seconds);
  while (std::chrono::steady_clock::now() < until) {
    std::istringstream lines(run("avahi-browse -rpt _sila._tcp 2>/dev/null"));
    bool seen = false;
    found.interfaces.clear();
    for (std::string line; std::getline(lines, line);) {
      auto f = splitFields(line, 10);
      if (f.size() == 10 && f[0] == "=" && f[3] == uuid && f[4] == "_sila._tcp") {
        seen = true;
        found.port = f[8];
        found.txt = txtStrings(f[9]);
        found.interfaces.push_back(f[1]);
      }
    }
    if (seen == present) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
  }
  return false;
}

std::string value(const std::vector<std::string>& txt, const std::string& key) {
  for (const auto& s : txt)
    if (s.rfind(key + "=", 0) == 0) return s.substr(key.size() + 1);
  return "<missing>";
}

// Whether this machine has a daemon at all: an announcement of a throwaway UUID succeeds.
bool daemonReachable(std::string& warning) {
  auto probe = announce(options("00000000-0000-4000-8000-00000000d00d", 9), warning);
  return probe != nullptr;
}

#define REQUIRE_DAEMON()                                                                                  \
  do {                                                                                                    \
    std::string why;                                                                                      \
    if (!daemonReachable(why)) {                                                                          \
      MESSAGE("SKIPPED: no Avahi daemon on this machine (" << why << "); start dbus and avahi-daemon");   \
      daemonMissing = true;                                                                               \
      return;                                                                                             \
    }                                                                                                     \
  } while (0)

}  // namespace

TEST_CASE("discovery: TXT records version, server_name, description, then the CA one line per record") {
  std::string cert, key, why;
  REQUIRE_MESSAGE(loadOrCreateSelfSigned(test::freshDir(), "6f1e0c3a-1234-4000-8000-000000000001", cert, key, why), why);
  AnnounceOptions o = options("6f1e0c3a-1234-4000-8000-000000000001", 50052);
  o.caPem = cert;
  auto txt = txtRecords(o);
  REQUIRE(txt.size() > 5);
  CHECK(txt[0] == "version=0.1.0");
  CHECK(txt[1] == "server_name=labseq robot");
  CHECK(txt[2] == "description=mobile lab robot, simulated lab");
  CHECK(txt[3] == "ca0=-----BEGIN CERTIFICATE-----");
  CHECK(txt.back() == "ca" + std::to_string(txt.size() - 4) + "=-----END CERTIFICATE-----");
  std::string joined;
  for (std::size_t i = 3; i < txt.size(); ++i) {
    CHECK(txt[i].rfind("ca" + std::to_string(i - 3) + "=", 0) == 0);
    CHECK(txt[i].find('\n') == std::string::npos);
    joined += txt[i].substr(txt[i].find('=') + 1) + "\n";
  }
  CHECK(joined == cert);

  // An operator's certificate is trusted by its own chain: no ca records.
  CHECK(txtRecords(options("6f1e0c3a-1234-4000-8000-000000000001", 50052)).size() == 3);
}

TEST_CASE("discovery: a TXT string is at most 255 bytes, cut between UTF-8 characters") {
  AnnounceOptions o = options("6f1e0c3a-1234-4000-8000-000000000001", 50052);
  o.description.clear();
  for (int i = 0; i < 200; ++i) o.description += "\xc3\xa4";  // 'ä', two bytes each
  auto txt = txtRecords(o);
  REQUIRE(txt.size() == 3);
  CHECK(txt[2].size() <= 255);
  CHECK(txt[2].size() >= 254);
  CHECK((txt[2].size() - std::string("description=").size()) % 2 == 0);
}

TEST_CASE("discovery: bad options are refused with a warning") {
  std::string warning;
  CHECK(announce(options("robot-1", 50052), warning) == nullptr);
  CHECK(warning.find("'robot-1' is not a UUID") != std::string::npos);
  CHECK(announce(options("6f1e0c3a-1234-4000-8000-000000000001", 0), warning) == nullptr);
  CHECK(warning.find("no port to announce") != std::string::npos);
}

// Run by the ctest entry labseq_test_sila_discovery_no_daemon, with the system bus pointed where
// nothing listens (what a machine without dbus/avahi-daemon looks like); libdbus reads that address
// once per process, hence an entry of its own.
TEST_CASE("discovery: no Avahi daemon reachable -> no announcement, a warning" * doctest::skip(std::getenv("LABSEQ_SILA_NO_DAEMON") == nullptr)) {
  const char* bus = std::getenv("DBUS_SYSTEM_BUS_ADDRESS");
  REQUIRE(bus != nullptr);
  REQUIRE(std::string(bus).find("/nonexistent/") != std::string::npos);
  std::string warning;
  auto a = announce(options("6f1e0c3a-1234-4000-8000-000000000002", 50052), warning);
  CHECK(a == nullptr);
  CHECK(warning.find("no Avahi daemon reachable") != std::string::npos);
  CHECK(warning.find("runs without mDNS announcement") != std::string::npos);
}

TEST_CASE("discovery: avahi-browse finds <uuid>._sila._tcp with its records, then sees it withdrawn") {
  REQUIRE_DAEMON();
  const std::string uuid = "6f1e0c3a-1234-4000-8000-" + std::to_string(100000000000 + ::getpid());
  std::string cert, key, why;
  REQUIRE_MESSAGE(loadOrCreateSelfSigned(test::freshDir(), uuid, cert, key, why), why);
  AnnounceOptions o = options(uuid, 50123);
  o.caPem = cert;
  std::string warning;
  auto a = announce(o, warning);
  REQUIRE_MESSAGE(a != nullptr, warning);
  CHECK(warning.empty());

  Resolved r;
  REQUIRE_MESSAGE(browse(uuid, true, r), "avahi-browse did not find " << uuid);
  CHECK(r.port == "50123");
  CHECK(value(r.txt, "version") == "0.1.0");
  CHECK(value(r.txt, "server_name") == "labseq robot");
  CHECK(value(r.txt, "description") == "mobile lab robot, simulated lab");
  std::string joined;
  for (int i = 0; value(r.txt, "ca" + std::to_string(i)) != "<missing>"; ++i)
    joined += value(r.txt, "ca" + std::to_string(i)) + "\n";
  CHECK(joined == cert);

  // The same UUID twice on one network is a copied identity: reported, not renamed.
  std::mutex mutex;
  std::string problem;
  AnnounceOptions copy = o;
  copy.port = 50124;  // another server: the same records would merely be one shared set
  copy.onProblem = [&](const std::string& text) {
    std::lock_guard lock(mutex);
    problem = text;
  };
  std::string second;
  auto twin = announce(copy, second);
  auto until = std::chrono::steady_clock::now() + std::chrono::seconds(8);
  auto reported = [&] {
    std::lock_guard lock(mutex);
    return !problem.empty();
  };
  while (twin && !reported() && std::chrono::steady_clock::now() < until)
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  {
    std::lock_guard lock(mutex);
    std::string said = twin ? problem : second;
    MESSAGE("the twin: " << said);
    CHECK(said.find(uuid) != std::string::npos);
  }
  twin.reset();

  a.reset();
  CHECK_MESSAGE(browse(uuid, false, r), "the service stayed announced after the announcement was destroyed");
}

TEST_CASE("discovery: a server bound to 127.0.0.1 is announced on the loopback interface only") {
  REQUIRE_DAEMON();
  const std::string uuid = "6f1e0c3a-1234-4000-9000-" + std::to_string(100000000000 + ::getpid());
  AnnounceOptions o = options(uuid, 50125);
  o.address = "127.0.0.1";
  std::string warning;
  auto a = announce(o, warning);
  REQUIRE_MESSAGE(a != nullptr, warning);
  Resolved r;
  REQUIRE_MESSAGE(browse(uuid, true, r), "avahi-browse did not find " << uuid);
  std::this_thread::sleep_for(std::chrono::milliseconds(500));  // every interface has answered by now
  REQUIRE(browse(uuid, true, r));
  for (const auto& i : r.interfaces) CHECK(i == "lo");
}

int main(int argc, char** argv) {
  doctest::Context context(argc, argv);
  int failed = context.run();
  if (failed != 0 || context.shouldExit()) return failed;
  return daemonMissing ? kSkipped : 0;
}
