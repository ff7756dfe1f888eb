#pragma once
// The self-signed certificate of a SiLA 2 server that has no operator's certificate (SiLA 2 Part B,
// "Encryption"): generated at first start, kept beside the journal, reused afterwards, so that a
// client that trusted it once (e.g. from the discovery's ca0, ca1, ... records) keeps trusting it.
//
// What it carries: subject and issuer CN "SiLA2" (the name Part B gives an untrusted certificate),
// the server UUID in the extension 1.3.6.1.4.1.58583 (the SiLA IANA private enterprise number; the
// extension's value is the UUID's 36 ASCII characters, as sila_python and sila_cpp write it), and
// `localhost`, the host name, 127.0.0.1 and ::1 as subject alternative names. Key: EC P-256.

#include <filesystem>
#include <string>

namespace labseq::sila {

// The files in `dir` (the journal's folder).
inline constexpr const char* kCertificateFile = "sila-certificate.pem";
inline constexpr const char* kKeyFile = "sila-key.pem";

// Loads `dir`/sila-certificate.pem and `dir`/sila-key.pem, or creates both when neither exists (the
// key with mode 0600). Refuses, with `why` naming the file and the reason: a symbolic link in
// either's place, a key readable by others or owned by another user, one file without the other,
// unreadable PEM, a key that is not the certificate's, a certificate of another server UUID or
// outside its validity. On failure nothing is created and the outputs are left empty.
bool loadOrCreateSelfSigned(const std::filesystem::path& dir, const std::string& serverUuid, std::string& certPem,
                            std::string& keyPem, std::string& why);

// The server UUID in a PEM certificate's 1.3.6.1.4.1.58583 extension; false (with `why`) when the
// PEM does not parse or has no such extension.
bool serverUuidOfCertificate(const std::string& certPem, std::string& uuid, std::string& why);

// True for the canonical text form of a UUID: 8-4-4-4-12 hexadecimal digits.
bool isUuid(const std::string& text);

}  // namespace labseq::sila
