#pragma once
// What `labseq serve` needs of the self-signed certificate that runtime/sila/discovery/certificate.hpp
// provides (its library labseq_sila_discovery): the same declaration, so that the two meet when
// both are in the tree. Linked only where that library is (LABSEQ_SILA_DISCOVERY).
#include <filesystem>
#include <string>

namespace labseq::sila {

inline constexpr const char* kSelfSignedCertificateFile = "sila-certificate.pem";
inline constexpr const char* kSelfSignedKeyFile = "sila-key.pem";

// Loads `dir`/sila-certificate.pem and `dir`/sila-key.pem, or creates both (self-signed, carrying
// `serverUuid`) when neither exists. False with `why` naming the file and the reason.
bool loadOrCreateSelfSigned(const std::filesystem::path& dir, const std::string& serverUuid, std::string& certPem,
                            std::string& keyPem, std::string& why);

}  // namespace labseq::sila
