#include "runtime/sila/sila_error.hpp"

#include "SiLAFramework.pb.h"

namespace labseq::sila {

namespace fw = sila2::org::silastandard;

namespace {
constexpr char kAlphabet[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";

grpc::Status aborted(const fw::SiLAError& e) { return grpc::Status(grpc::StatusCode::ABORTED, base64(e.SerializeAsString())); }
}  // namespace

std::string base64(const std::string& bytes) {
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  std::size_t i = 0;
  for (; i + 2 < bytes.size(); i += 3) {
    const uint32_t v = static_cast<unsigned char>(bytes[i]) << 16 | static_cast<unsigned char>(bytes[i + 1]) << 8 | static_cast<unsigned char>(bytes[i + 2]);
    for (int k = 18; k >= 0; k -= 6) out += kAlphabet[(v >> k) & 63];
  }
  if (i < bytes.size()) {
    uint32_t v = static_cast<unsigned char>(bytes[i]) << 16;
    if (i + 1 < bytes.size()) v |= static_cast<unsigned char>(bytes[i + 1]) << 8;
    out += kAlphabet[(v >> 18) & 63];
    out += kAlphabet[(v >> 12) & 63];
    out += i + 1 < bytes.size() ? kAlphabet[(v >> 6) & 63] : '=';
    out += '=';
  }
  return out;
}

bool unbase64(const std::string& text, std::string& bytes) {
  bytes.clear();
  uint32_t acc = 0;
  int bits = 0;
  for (char c : text) {
    if (c == '=') break;
    const char* p = std::char_traits<char>::find(kAlphabet, 64, c);
    if (!p) return false;
    acc = acc << 6 | static_cast<uint32_t>(p - kAlphabet);
    bits += 6;
    if (bits >= 8) {
      bits -= 8;
      bytes += static_cast<char>((acc >> bits) & 0xff);
    }
  }
  return true;
}

grpc::Status definedError(const std::string& feature, const std::string& id, const std::string& message) {
  fw::SiLAError e;
  e.mutable_definedexecutionerror()->set_erroridentifier(feature + "/DefinedExecutionError/" + id);
  e.mutable_definedexecutionerror()->set_message(message);
  return aborted(e);
}

grpc::Status validationError(const std::string& parameter, const std::string& message) {
  fw::SiLAError e;
  e.mutable_validationerror()->set_parameter(parameter);
  e.mutable_validationerror()->set_message(message);
  return aborted(e);
}

grpc::Status undefinedError(const std::string& message) {
  fw::SiLAError e;
  e.mutable_undefinedexecutionerror()->set_message(message);
  return aborted(e);
}

grpc::Status frameworkError(Framework type, const std::string& message) {
  fw::SiLAError e;
  e.mutable_frameworkerror()->set_errortype(static_cast<fw::FrameworkError::ErrorType>(type));
  e.mutable_frameworkerror()->set_message(message);
  return aborted(e);
}

bool decodeSilaError(const grpc::Status& status, std::string& serialized) {
  return status.error_code() == grpc::StatusCode::ABORTED && unbase64(status.error_message(), serialized);
}

}  // namespace labseq::sila
