#include "runtime/sila/discovery/certificate.hpp"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <fcntl.h>
#include <memory>
#include <openssl/bn.h>
#include <openssl/ec.h>
#include <openssl/err.h>
#include <openssl/evp.h>
#include <openssl/pem.h>
#include <openssl/x509.h>
#include <openssl/x509v3.h>
#include <sys/stat.h>
#include <unistd.h>

namespace labseq::sila {
namespace {

constexpr const char* kUuidOid = "1.3.6.1.4.1.58583";
constexpr long kValidDays = 3650;
constexpr std::size_t kMaxPemBytes = 64 * 1024;

template <typename T, void (*Free)(T*)>
struct Deleter {
  void operator()(T* p) const { Free(p); }
};
using Bio = std::unique_ptr<BIO, Deleter<BIO, BIO_free_all>>;
using Pkey = std::unique_ptr<EVP_PKEY, Deleter<EVP_PKEY, EVP_PKEY_free>>;
using Cert = std::unique_ptr<X509, Deleter<X509, X509_free>>;
using Ext = std::unique_ptr<X509_EXTENSION, Deleter<X509_EXTENSION, X509_EXTENSION_free>>;
using Object = std::unique_ptr<ASN1_OBJECT, Deleter<ASN1_OBJECT, ASN1_OBJECT_free>>;
using Octets = std::unique_ptr<ASN1_OCTET_STRING, Deleter<ASN1_OCTET_STRING, ASN1_OCTET_STRING_free>>;
using Bignum = std::unique_ptr<BIGNUM, Deleter<BIGNUM, BN_free>>;

// OpenSSL's reason for the last failure, and an empty error queue afterwards.
std::string sslReason() {
  unsigned long code = ERR_get_error();
  ERR_clear_error();
  if (code == 0) return "unknown OpenSSL error";
  char text[256];
  ERR_error_string_n(code, text, sizeof text);
  return text;
}

std::string bioText(BIO* bio) {
  char* data = nullptr;
  long n = BIO_get_mem_data(bio, &data);
  return n > 0 ? std::string(data, static_cast<std::size_t>(n)) : std::string();
}

Cert parseCertificate(const std::string& pem) {
  Bio bio(BIO_new_mem_buf(pem.data(), static_cast<int>(pem.size())));
  return Cert(bio ? PEM_read_bio_X509(bio.get(), nullptr, nullptr, nullptr) : nullptr);
}

// Host names fit for a DNS subject alternative name (letters, digits, '-', '.'); others are left out.
bool isDnsName(const std::string& name) {
  if (name.empty() || name.size() > 253) return false;
  for (char c : name) {
    bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '-' || c == '.';
    if (!ok) return false;
  }
  return true;
}

std::string subjectAltNames() {
  std::string names = "DNS:localhost,IP:127.0.0.1,IP:::1";
  char host[256] = {};
  if (::gethostname(host, sizeof host - 1) == 0 && isDnsName(host) && std::strcmp(host, "localhost") != 0) {
    names += ",DNS:" + std::string(host);
    // Avahi resolves a discovered server to HOST.local; a client that connects by that name checks it.
    if (std::strchr(host, '.') == nullptr) names += ",DNS:" + std::string(host) + ".local";
  }
  return names;
}

bool addExtension(X509* cert, int nid, const std::string& value, std::string& why) {
  X509V3_CTX ctx;
  X509V3_set_ctx_nodb(&ctx);
  X509V3_set_ctx(&ctx, cert, cert, nullptr, nullptr, 0);
  Ext ext(X509V3_EXT_conf_nid(nullptr, &ctx, nid, value.c_str()));
  if (!ext || X509_add_ext(cert, ext.get(), -1) != 1) {
    why = "cannot add the certificate extension '" + value + "': " + sslReason();
    return false;
  }
  return true;
}

bool addUuidExtension(X509* cert, const std::string& serverUuid, std::string& why) {
  Object oid(OBJ_txt2obj(kUuidOid, 1));
  Octets value(ASN1_OCTET_STRING_new());
  if (!oid || !value ||
      ASN1_OCTET_STRING_set(value.get(), reinterpret_cast<const unsigned char*>(serverUuid.data()),
                            static_cast<int>(serverUuid.size())) != 1) {
    why = "cannot encode the server UUID extension: " + sslReason();
    return false;
  }
  Ext ext(X509_EXTENSION_create_by_OBJ(nullptr, oid.get(), 0, value.get()));
  if (!ext || X509_add_ext(cert, ext.get(), -1) != 1) {
    why = "cannot add the server UUID extension: " + sslReason();
    return false;
  }
  return true;
}

bool generate(const std::string& serverUuid, std::string& certPem, std::string& keyPem, std::string& why) {
  Pkey key(EVP_EC_gen("P-256"));
  Cert cert(X509_new());
  Bignum serial(BN_new());
  if (!key || !cert || !serial) {
    why = "cannot generate the key: " + sslReason();
    return false;
  }
  X509_NAME* name = X509_get_subject_name(cert.get());
  bool ok = X509_set_version(cert.get(), X509_VERSION_3) == 1 &&
            BN_rand(serial.get(), 127, BN_RAND_TOP_ANY, BN_RAND_BOTTOM_ANY) == 1 &&
            BN_to_ASN1_INTEGER(serial.get(), X509_get_serialNumber(cert.get())) != nullptr &&
            // An hour back: a client whose clock is a little behind still accepts it.
            X509_gmtime_adj(X509_getm_notBefore(cert.get()), -3600) != nullptr &&
            X509_time_adj_ex(X509_getm_notAfter(cert.get()), static_cast<int>(kValidDays), 0, nullptr) != nullptr &&
            X509_set_pubkey(cert.get(), key.get()) == 1 &&
            X509_NAME_add_entry_by_txt(name, "O", MBSTRING_ASC, reinterpret_cast<const unsigned char*>("labseq"), -1, -1, 0) == 1 &&
            X509_NAME_add_entry_by_txt(name, "CN", MBSTRING_ASC, reinterpret_cast<const unsigned char*>("SiLA2"), -1, -1, 0) == 1 &&
            X509_set_issuer_name(cert.get(), name) == 1;
  if (!ok) {
    why = "cannot fill in the certificate: " + sslReason();
    return false;
  }
  // Its own authority: a client pins it as the root it trusts (what the ca0.. records carry).
  if (!addExtension(cert.get(), NID_basic_constraints, "critical,CA:TRUE", why) ||
      !addExtension(cert.get(), NID_key_usage, "critical,digitalSignature,keyCertSign", why) ||
      !addExtension(cert.get(), NID_ext_key_usage, "serverAuth", why) ||
      !addExtension(cert.get(), NID_subject_key_identifier, "hash", why) ||
      !addExtension(cert.get(), NID_subject_alt_name, subjectAltNames(), why) ||
      !addUuidExtension(cert.get(), serverUuid, why))
    return false;
  if (X509_sign(cert.get(), key.get(), EVP_sha256()) <= 0) {
    why = "cannot sign the certificate: " + sslReason();
    return false;
  }
  Bio certBio(BIO_new(BIO_s_mem()));
  Bio keyBio(BIO_new(BIO_s_mem()));
  if (!certBio || !keyBio || PEM_write_bio_X509(certBio.get(), cert.get()) != 1 ||
      PEM_write_bio_PrivateKey(keyBio.get(), key.get(), nullptr, nullptr, 0, nullptr, nullptr) != 1) {
    why = "cannot write the certificate as PEM: " + sslReason();
    return false;
  }
  certPem = bioText(certBio.get());
  keyPem = bioText(keyBio.get());
  return true;
}

// Reads a file that must be a regular file and not a symbolic link; `secret` adds: owned by this
// user and neither readable nor writable by others.
bool readFile(const std::filesystem::path& path, bool secret, std::string& content, std::string& why) {
  const std::string p = path.string();
  // O_NONBLOCK: a FIFO planted in its place must not hang the start in open().
  int fd = ::open(p.c_str(), O_RDONLY | O_CLOEXEC | O_NOFOLLOW | O_NONBLOCK | O_NOCTTY);
  if (fd < 0) {
    if (errno == ELOOP) why = "'" + p + "' is a symbolic link; refused (give the real file's folder)";
    else why = "cannot open '" + p + "': " + std::strerror(errno);
    return false;
  }
  struct stat st {};
  if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
    ::close(fd);
    why = "'" + p + "' is not a regular file";
    return false;
  }
  if (secret && (st.st_mode & 077) != 0) {
    ::close(fd);
    char mode[8];
    std::snprintf(mode, sizeof mode, "%03o", static_cast<unsigned>(st.st_mode & 0777));
    why = "the private key '" + p + "' is readable or writable by others (mode " + mode + "); chmod 600 it";
    return false;
  }
  if (secret && st.st_uid != ::geteuid()) {
    ::close(fd);
    why = "the private key '" + p + "' belongs to another user";
    return false;
  }
  if (static_cast<std::size_t>(st.st_size) > kMaxPemBytes) {
    ::close(fd);
    why = "'" + p + "' is " + std::to_string(st.st_size) + " bytes, more than a PEM file of " +
          std::to_string(kMaxPemBytes) + " bytes can be";
    return false;
  }
  content.assign(static_cast<std::size_t>(st.st_size), '\0');
  std::size_t got = 0;
  while (got < content.size()) {
    ssize_t n = ::read(fd, content.data() + got, content.size() - got);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) break;
    got += static_cast<std::size_t>(n);
  }
  ::close(fd);
  content.resize(got);
  return true;
}

// Creates a new file (never replacing one, never through a symbolic link) and syncs it.
bool writeNewFile(const std::filesystem::path& path, const std::string& content, mode_t mode, std::string& why) {
  const std::string p = path.string();
  int fd = ::open(p.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC | O_NOFOLLOW, mode);
  if (fd < 0) {
    why = "cannot create '" + p + "': " + std::strerror(errno);
    return false;
  }
  bool ok = ::write(fd, content.data(), content.size()) == static_cast<ssize_t>(content.size()) && ::fsync(fd) == 0;
  int err = errno;
  ::close(fd);
  if (!ok) {
    ::unlink(p.c_str());
    why = "cannot write '" + p + "': " + std::strerror(err);
    return false;
  }
  return true;
}

// Whether something (a file, a link, anything) is at `path`.
bool present(const std::filesystem::path& path) {
  struct stat st {};
  return ::lstat(path.c_str(), &st) == 0;
}

bool checkPair(const std::filesystem::path& certPath, const std::filesystem::path& keyPath, const std::string& certPem,
               const std::string& keyPem, const std::string& serverUuid, std::string& why) {
  Cert cert = parseCertificate(certPem);
  if (!cert) {
    why = "'" + certPath.string() + "' holds no PEM certificate: " + sslReason();
    return false;
  }
  Bio bio(BIO_new_mem_buf(keyPem.data(), static_cast<int>(keyPem.size())));
  Pkey key(bio ? PEM_read_bio_PrivateKey(bio.get(), nullptr, nullptr, nullptr) : nullptr);
  if (!key) {
    why = "'" + keyPath.string() + "' holds no unencrypted PEM private key: " + sslReason();
    return false;
  }
  if (X509_check_private_key(cert.get(), key.get()) != 1) {
    ERR_clear_error();
    why = "the key '" + keyPath.string() + "' is not the key of the certificate '" + certPath.string() +
          "'; delete both to generate a new pair";
    return false;
  }
  std::string uuid;
  if (!serverUuidOfCertificate(certPem, uuid, why)) {
    why = "'" + certPath.string() + "': " + why;
    return false;
  }
  if (uuid != serverUuid) {
    why = "the certificate '" + certPath.string() + "' belongs to the server UUID " + uuid + ", not to this server's " +
          serverUuid + "; delete it and '" + keyPath.string() + "' to generate a new pair";
    return false;
  }
  if (X509_cmp_current_time(X509_get0_notBefore(cert.get())) > 0) {
    why = "the certificate '" + certPath.string() + "' is not valid yet (is the clock right?)";
    return false;
  }
  if (X509_cmp_current_time(X509_get0_notAfter(cert.get())) < 0) {
    why = "the certificate '" + certPath.string() + "' has expired; delete it and '" + keyPath.string() +
          "' to generate a new pair (clients that trusted the old one must trust the new one)";
    return false;
  }
  return true;
}

}  // namespace

bool isUuid(const std::string& text) {
  if (text.size() != 36) return false;
  for (std::size_t i = 0; i < text.size(); ++i) {
    char c = text[i];
    bool dash = i == 8 || i == 13 || i == 18 || i == 23;
    bool hex = (c >= '0' && c <= '9') || (c >= 'a' && c <= 'f') || (c >= 'A' && c <= 'F');
    if (dash ? c != '-' : !hex) return false;
  }
  return true;
}

bool serverUuidOfCertificate(const std::string& certPem, std::string& uuid, std::string& why) {
  Cert cert = parseCertificate(certPem);
  if (!cert) {
    why = "no PEM certificate: " + sslReason();
    return false;
  }
  Object oid(OBJ_txt2obj(kUuidOid, 1));
  int at = oid ? X509_get_ext_by_OBJ(cert.get(), oid.get(), -1) : -1;
  if (at < 0) {
    why = std::string("the certificate has no server UUID extension (") + kUuidOid + ")";
    return false;
  }
  const ASN1_OCTET_STRING* data = X509_EXTENSION_get_data(X509_get_ext(cert.get(), at));
  uuid.assign(reinterpret_cast<const char*>(ASN1_STRING_get0_data(data)), static_cast<std::size_t>(ASN1_STRING_length(data)));
  return true;
}

bool loadOrCreateSelfSigned(const std::filesystem::path& dir, const std::string& serverUuid, std::string& certPem,
                            std::string& keyPem, std::string& why) {
  certPem.clear();
  keyPem.clear();
  if (!isUuid(serverUuid)) {
    why = "the server UUID '" + serverUuid + "' is not a UUID (8-4-4-4-12 hexadecimal digits)";
    return false;
  }
  const std::filesystem::path certPath = dir / kCertificateFile;
  const std::filesystem::path keyPath = dir / kKeyFile;
  bool haveCert = present(certPath);
  bool haveKey = present(keyPath);
  std::string cert, key;
  if (haveCert != haveKey) {
    why = haveCert ? "the certificate '" + certPath.string() + "' has no key beside it ('" + keyPath.string() +
                         "'); restore the key or delete the certificate to generate a new pair"
                   : "the key '" + keyPath.string() + "' has no certificate beside it ('" + certPath.string() +
                         "'); restore the certificate or delete the key to generate a new pair";
    return false;
  }
  if (haveCert) {
    if (!readFile(certPath, false, cert, why) || !readFile(keyPath, true, key, why) ||
        !checkPair(certPath, keyPath, cert, key, serverUuid, why))
      return false;
  } else {
    if (!generate(serverUuid, cert, key, why)) return false;
    // The key first: a start interrupted between the two leaves a key without a certificate,
    // which the next start refuses by name rather than trusting half a pair.
    if (!writeNewFile(keyPath, key, 0600, why)) return false;
    if (!writeNewFile(certPath, cert, 0644, why)) {
      ::unlink(keyPath.c_str());
      return false;
    }
  }
  certPem = std::move(cert);
  keyPem = std::move(key);
  return true;
}

}  // namespace labseq::sila
