// The TLS cipher policy (docs/server.md, "TLS"), checked with OpenSSL's own client: TLS 1.3, and
// TLS 1.2 with forward-secret AEAD suites only; static-RSA key exchange, CBC with SHA-1 and TLS 1.1
// are refused by the server even when the client offers nothing else.
#include <doctest/doctest.h>

#include <cstdio>
#include <cstdlib>
#include <string>

#include "test/runtime/server/fixture.hpp"
#include "test/runtime/server/hostile.hpp"

using namespace labseq;
using namespace labseq::test;

namespace {
// Runs openssl s_client with `args` against the port; the exit status is 0 when the handshake
// succeeded. The negotiated cipher line ("Cipher is ...") goes to `cipher`.
int sClient(uint16_t port, const std::string& args, std::string* cipher = nullptr) {
  std::string cmd = "timeout 20 openssl s_client -connect 127.0.0.1:" + std::to_string(port) + " " + args + " </dev/null 2>&1";
  FILE* p = ::popen(cmd.c_str(), "r");
  if (!p) return -1;
  std::string out;
  char buf[4096];
  while (std::size_t n = std::fread(buf, 1, sizeof buf, p)) out.append(buf, n);
  int rc = ::pclose(p);
  if (cipher) {
    auto at = out.find("Cipher is ");
    *cipher = at == std::string::npos ? std::string() : out.substr(at + 10, out.find('\n', at) - at - 10);
  }
  return rc;
}
}  // namespace

TEST_CASE("TLS policy: 1.3 and ECDHE AEAD 1.2 suites only, verified with openssl s_client") {
  std::string dir = tmpDir("tlspolicy");
  std::string cmd = "openssl req -x509 -newkey rsa:2048 -nodes -keyout " + dir + "/key.pem -out " + dir +
                    "/cert.pem -days 2 -subj /CN=localhost -addext subjectAltName=IP:127.0.0.1 >/dev/null 2>&1";
  REQUIRE(std::system(cmd.c_str()) == 0);
  LogSink log;
  Rig rig("tlspolicyrig", 0.002, {"test/runtime/server/scripts"}, false, dir + "/cert.pem", dir + "/key.pem",
          [&](server::ServerOptions& so) { so.log = log.sink(); });
  const uint16_t port = rig.srv->port();
  std::string cipher;

  // Accepted.
  CHECK(sClient(port, "-tls1_3", &cipher) == 0);
  CHECK(cipher.find("TLS_") != std::string::npos);
  CHECK(sClient(port, "-tls1_2 -cipher ECDHE-RSA-AES128-GCM-SHA256", &cipher) == 0);
  CHECK(cipher == "ECDHE-RSA-AES128-GCM-SHA256");
  CHECK(sClient(port, "-tls1_2 -cipher ECDHE-RSA-CHACHA20-POLY1305") == 0);
  // Offered first, a static-RSA suite is passed over for the forward-secret one.
  CHECK(sClient(port, "-tls1_2 -cipher AES256-GCM-SHA384:ECDHE-RSA-AES256-GCM-SHA384", &cipher) == 0);
  CHECK(cipher == "ECDHE-RSA-AES256-GCM-SHA384");

  // Refused: @SECLEVEL=0 makes the client offer them; the server must say no.
  const std::size_t failedBefore = log.count("TLS handshake failed");
  CHECK(sClient(port, "-tls1_2 -cipher 'AES128-GCM-SHA256:@SECLEVEL=0'") != 0);      // static RSA, AEAD
  CHECK(sClient(port, "-tls1_2 -cipher 'AES128-SHA:@SECLEVEL=0'") != 0);             // static RSA, CBC-SHA1
  CHECK(sClient(port, "-tls1_2 -cipher 'ECDHE-RSA-AES128-SHA:@SECLEVEL=0'") != 0);   // ECDHE, CBC-SHA1
  CHECK(sClient(port, "-tls1_2 -cipher 'ECDHE-RSA-AES128-SHA256:@SECLEVEL=0'") != 0);  // ECDHE, CBC
  CHECK(sClient(port, "-tls1_2 -cipher 'DHE-RSA-AES128-GCM-SHA256:@SECLEVEL=0'") != 0);  // finite-field DHE
  CHECK(sClient(port, "-tls1_1 -cipher 'DEFAULT:@SECLEVEL=0'") != 0);
  CHECK(log.count("TLS handshake failed") >= failedBefore + 5);
  CHECK(log.count("no shared cipher") >= 5);
}

TEST_CASE("TLS: a connection that never finishes its handshake is dropped at the handshake deadline") {
  std::string dir = tmpDir("tlsdeadline");
  std::string cmd = "openssl req -x509 -newkey rsa:2048 -nodes -keyout " + dir + "/key.pem -out " + dir +
                    "/cert.pem -days 2 -subj /CN=localhost >/dev/null 2>&1";
  REQUIRE(std::system(cmd.c_str()) == 0);
  LogSink log;
  Rig rig("tlsdeadlinerig", 0.002, {"test/runtime/server/scripts"}, false, dir + "/cert.pem", dir + "/key.pem", [&](server::ServerOptions& so) {
    so.handshakeTimeout = 0.5;
    so.authTimeout = 60;  // the handshake deadline, not the auth one, must drop them
    so.log = log.sink();
  });
  int silent = rawConnect(rig.srv->port());
  int partial = rawConnect(rig.srv->port());
  REQUIRE(silent >= 0);
  REQUIRE(partial >= 0);
  REQUIRE(rawSend(partial, std::string("\x16\x03\x01\x02\x00\x01", 6)));  // the start of a ClientHello, then nothing
  CHECK(closedWithin(silent, 5));
  CHECK(closedWithin(partial, 5));
  CHECK(log.count("TLS handshake not done in time") == 2);
  ::close(silent);
  ::close(partial);
}
