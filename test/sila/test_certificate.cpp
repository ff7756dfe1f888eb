// The self-signed certificate of a SiLA server without an operator's certificate: created once with
// a private key of mode 0600, reused afterwards, the server UUID in its 1.3.6.1.4.1.58583 extension,
// and every bad file refused by name without creating or changing anything.
#include <doctest/doctest.h>

#include <fstream>
#include <openssl/pem.h>
#include <openssl/x509.h>
#include <openssl/x509v3.h>
#include <sstream>
#include <sys/stat.h>

#include "runtime/sila/discovery/certificate.hpp"
#include "test/sila/tmp_dir.hpp"

using namespace labseq::sila;
namespace fs = std::filesystem;

namespace {

const std::string kUuid = "2b9c0a51-6f3e-4d8a-9c1b-7e5f00d1a2c3";

std::string readAll(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream out;
  out << in.rdbuf();
  return out.str();
}

void writeAll(const fs::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << text;
}

struct Pair {
  std::string cert, key, why;
  bool ok = false;
};

Pair load(const fs::path& dir, const std::string& uuid = kUuid) {
  Pair p;
  p.ok = loadOrCreateSelfSigned(dir, uuid, p.cert, p.key, p.why);
  return p;
}

X509* parse(const std::string& pem) {
  BIO* bio = BIO_new_mem_buf(pem.data(), static_cast<int>(pem.size()));
  X509* cert = PEM_read_bio_X509(bio, nullptr, nullptr, nullptr);
  BIO_free(bio);
  return cert;
}

}  // namespace

TEST_CASE("certificate: created at first start, the key 0600, then reused unchanged") {
  fs::path dir = test::freshDir();
  REQUIRE(!dir.empty());
  Pair first = load(dir);
  REQUIRE_MESSAGE(first.ok, first.why);
  CHECK(first.cert.find("-----BEGIN CERTIFICATE-----") == 0);
  CHECK(first.key.find("-----BEGIN PRIVATE KEY-----") == 0);
  CHECK(readAll(dir / kCertificateFile) == first.cert);
  CHECK(readAll(dir / kKeyFile) == first.key);
  struct stat st {};
  REQUIRE(::stat((dir / kKeyFile).c_str(), &st) == 0);
  CHECK((st.st_mode & 0777) == 0600);

  Pair again = load(dir);
  REQUIRE_MESSAGE(again.ok, again.why);
  CHECK(again.cert == first.cert);
  CHECK(again.key == first.key);

  // Another folder is another server: a new pair, not a copy.
  Pair other = load(test::freshDir());
  REQUIRE(other.ok);
  CHECK(other.cert != first.cert);
}

TEST_CASE("certificate: the server UUID extension, CN SiLA2, localhost, its own key, self-signed") {
  fs::path dir = test::freshDir();
  Pair p = load(dir);
  REQUIRE_MESSAGE(p.ok, p.why);
  std::string uuid, why;
  REQUIRE_MESSAGE(serverUuidOfCertificate(p.cert, uuid, why), why);
  CHECK(uuid == kUuid);

  X509* cert = parse(p.cert);
  REQUIRE(cert != nullptr);
  // The extension read by its dotted OID, independently of serverUuidOfCertificate.
  ASN1_OBJECT* oid = OBJ_txt2obj("1.3.6.1.4.1.58583", 1);
  int at = X509_get_ext_by_OBJ(cert, oid, -1);
  ASN1_OBJECT_free(oid);
  REQUIRE(at >= 0);
  const ASN1_OCTET_STRING* value = X509_EXTENSION_get_data(X509_get_ext(cert, at));
  CHECK(std::string(reinterpret_cast<const char*>(ASN1_STRING_get0_data(value)),
                    static_cast<std::size_t>(ASN1_STRING_length(value))) == kUuid);
  char cn[64] = {};
  X509_NAME_get_text_by_NID(X509_get_subject_name(cert), NID_commonName, cn, sizeof cn);
  CHECK(std::string(cn) == "SiLA2");
  CHECK(X509_check_host(cert, "localhost", 0, 0, nullptr) == 1);
  CHECK(X509_check_ip_asc(cert, "127.0.0.1", 0) == 1);
  CHECK(X509_check_host(cert, "elsewhere.example", 0, 0, nullptr) != 1);
  CHECK(X509_check_issued(cert, cert) == X509_V_OK);
  CHECK(X509_cmp_current_time(X509_get0_notAfter(cert)) > 0);

  BIO* bio = BIO_new_mem_buf(p.key.data(), static_cast<int>(p.key.size()));
  EVP_PKEY* key = PEM_read_bio_PrivateKey(bio, nullptr, nullptr, nullptr);
  BIO_free(bio);
  REQUIRE(key != nullptr);
  CHECK(X509_check_private_key(cert, key) == 1);
  EVP_PKEY_free(key);
  X509_free(cert);
}

TEST_CASE("certificate: a bad file is refused by name, nothing is changed and nothing returned") {
  fs::path dir = test::freshDir();
  REQUIRE(load(dir).ok);
  std::string goodKey = readAll(dir / kKeyFile);

  SUBCASE("a certificate file that holds no PEM") {
    writeAll(dir / kCertificateFile, "not a certificate\n");
    Pair p = load(dir);
    CHECK_FALSE(p.ok);
    CHECK(p.why.find((dir / kCertificateFile).string()) != std::string::npos);
    CHECK(p.why.find("holds no PEM certificate") != std::string::npos);
    CHECK(p.cert.empty());
    CHECK(p.key.empty());
    CHECK(readAll(dir / kCertificateFile) == "not a certificate\n");
  }
  SUBCASE("a key readable by others") {
    ::chmod((dir / kKeyFile).c_str(), 0644);
    Pair p = load(dir);
    CHECK_FALSE(p.ok);
    CHECK(p.why.find("readable or writable by others (mode 644)") != std::string::npos);
    CHECK(p.key.empty());
  }
  SUBCASE("a symbolic link in the key's place") {
    fs::rename(dir / kKeyFile, dir / "elsewhere.pem");
    fs::create_symlink(dir / "elsewhere.pem", dir / kKeyFile);
    Pair p = load(dir);
    CHECK_FALSE(p.ok);
    CHECK(p.why.find("is a symbolic link; refused") != std::string::npos);
  }
  SUBCASE("the key of another certificate") {
    fs::path other = test::freshDir();
    REQUIRE(load(other).ok);
    fs::remove(dir / kKeyFile);
    fs::copy_file(other / kKeyFile, dir / kKeyFile);
    Pair p = load(dir);
    CHECK_FALSE(p.ok);
    CHECK(p.why.find("is not the key of the certificate") != std::string::npos);
  }
  SUBCASE("the certificate of another server UUID") {
    Pair p = load(dir, "00000000-1111-4222-8333-444444444444");
    CHECK_FALSE(p.ok);
    CHECK(p.why.find("belongs to the server UUID " + kUuid) != std::string::npos);
    CHECK(readAll(dir / kKeyFile) == goodKey);
  }
  SUBCASE("a key without its certificate") {
    fs::remove(dir / kCertificateFile);
    Pair p = load(dir);
    CHECK_FALSE(p.ok);
    CHECK(p.why.find("has no certificate beside it") != std::string::npos);
    CHECK_FALSE(fs::exists(dir / kCertificateFile));
    CHECK(readAll(dir / kKeyFile) == goodKey);
  }
}

TEST_CASE("certificate: no UUID or no folder: refused, nothing created") {
  fs::path dir = test::freshDir();
  Pair notUuid = load(dir, "robot-1");
  CHECK_FALSE(notUuid.ok);
  CHECK(notUuid.why.find("'robot-1' is not a UUID") != std::string::npos);
  CHECK(fs::is_empty(dir));

  Pair noDir = load(dir / "missing");
  CHECK_FALSE(noDir.ok);
  CHECK(noDir.why.find("cannot create '" + (dir / "missing" / kKeyFile).string()) != std::string::npos);
  CHECK(fs::is_empty(dir));
}

TEST_CASE("certificate: isUuid takes the 8-4-4-4-12 form only") {
  CHECK(isUuid(kUuid));
  CHECK(isUuid("2B9C0A51-6F3E-4D8A-9C1B-7E5F00D1A2C3"));
  CHECK_FALSE(isUuid("2b9c0a51-6f3e-4d8a-9c1b-7e5f00d1a2c"));
  CHECK_FALSE(isUuid("2b9c0a516f3e-4d8a-9c1b-7e5f00d1a2c3-"));
  CHECK_FALSE(isUuid("2b9c0a51-6f3e-4d8a-9c1b-7e5f00d1a2cg"));
}
