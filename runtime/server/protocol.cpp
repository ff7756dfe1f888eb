#include "runtime/server/protocol.hpp"

namespace labseq::server {

void FrameReader::compact() {
  if (pos_ == buf_.size()) {
    if (buf_.capacity() > kKeptCapacity) std::string().swap(buf_);
    else buf_.clear();
    pos_ = 0;
  } else if (pos_ > (1u << 16)) {
    buf_.erase(0, pos_);
    pos_ = 0;
  }
}

FrameReader::Result FrameReader::next(std::string& out) {
  if (buf_.size() - pos_ < 4) {
    compact();
    return Result::NeedMore;
  }
  const auto* p = reinterpret_cast<const unsigned char*>(buf_.data() + pos_);
  announced_ = (uint32_t(p[0]) << 24) | (uint32_t(p[1]) << 16) | (uint32_t(p[2]) << 8) | uint32_t(p[3]);
  if (announced_ == 0) return Result::Empty;
  if (announced_ > max_) return Result::TooLarge;
  if (buf_.size() - pos_ - 4 < announced_) return Result::NeedMore;
  out.assign(buf_, pos_ + 4, announced_);
  pos_ += 4 + announced_;
  compact();
  return Result::Frame;
}

std::string frame(std::string_view payload) {
  std::string out;
  out.reserve(payload.size() + 4);
  const auto n = static_cast<uint32_t>(payload.size());
  out.push_back(static_cast<char>((n >> 24) & 0xff));
  out.push_back(static_cast<char>((n >> 16) & 0xff));
  out.push_back(static_cast<char>((n >> 8) & 0xff));
  out.push_back(static_cast<char>(n & 0xff));
  out.append(payload);
  return out;
}

bool parseRequest(std::string_view text, Request& out, RpcError& err, json& id) {
  id = nullptr;
  json j = json::parse(text, nullptr, /*allow_exceptions=*/false);
  if (j.is_discarded()) {
    err = {code::kParseError, "parse error: the message is not valid JSON", nullptr};
    return false;
  }
  if (j.is_array()) {
    err = {code::kInvalidRequest, "batch requests are not supported: send one request per frame", nullptr};
    return false;
  }
  if (!j.is_object()) {
    err = {code::kInvalidRequest, "invalid request: expected a JSON object", nullptr};
    return false;
  }
  auto idIt = j.find("id");
  bool hasId = idIt != j.end();
  if (hasId) {
    if (!(idIt->is_string() || idIt->is_number_integer() || idIt->is_number_unsigned() || idIt->is_null())) {
      err = {code::kInvalidRequest, "invalid request: 'id' must be a string, an integer or null", nullptr};
      return false;
    }
    id = *idIt;
  }
  auto ver = j.find("jsonrpc");
  if (ver == j.end() || !ver->is_string() || ver->get<std::string>() != "2.0") {
    err = {code::kInvalidRequest, "invalid request: 'jsonrpc' must be \"2.0\"", nullptr};
    return false;
  }
  auto m = j.find("method");
  if (m == j.end() || !m->is_string()) {
    err = {code::kInvalidRequest, "invalid request: 'method' must be a string", nullptr};
    return false;
  }
  out.method = m->get<std::string>();
  out.id = id;
  out.notification = !hasId;
  auto p = j.find("params");
  if (p == j.end() || p->is_null()) {
    out.params = json::object();
  } else if (p->is_object()) {
    out.params = std::move(*p);
  } else {
    err = {code::kInvalidParams, "invalid params: 'params' must be an object (named parameters)", nullptr};
    return false;
  }
  return true;
}

std::string makeResult(const json& id, json result) {
  json j = {{"jsonrpc", "2.0"}, {"id", id}, {"result", std::move(result)}};
  return j.dump(-1, ' ', false, json::error_handler_t::replace);
}

std::string makeError(const json& id, const RpcError& err) {
  json e = {{"code", err.code}, {"message", err.message}};
  if (!err.data.is_null()) e["data"] = err.data;
  json j = {{"jsonrpc", "2.0"}, {"id", id}, {"error", std::move(e)}};
  return j.dump(-1, ' ', false, json::error_handler_t::replace);
}

std::string makeNotification(std::string_view method, json params) {
  json j = {{"jsonrpc", "2.0"}, {"method", method}, {"params", std::move(params)}};
  return j.dump(-1, ' ', false, json::error_handler_t::replace);
}

namespace {
bool missing(const json& params, const char* name, RpcError& err, bool required, json::const_iterator& it) {
  it = params.find(name);
  if (it == params.end() || it->is_null()) {
    if (required) err = {code::kInvalidParams, std::string("invalid params: '") + name + "' is required", nullptr};
    return true;
  }
  return false;
}
bool wrongType(RpcError& err, const char* name, const char* type) {
  err = {code::kInvalidParams, std::string("invalid params: '") + name + "' must be " + type, nullptr};
  return false;
}
}  // namespace

bool paramString(const json& params, const char* name, std::string& out, RpcError& err, bool required) {
  json::const_iterator it;
  if (missing(params, name, err, required, it)) return !required;
  if (!it->is_string()) return wrongType(err, name, "a string");
  out = it->get<std::string>();
  return true;
}
bool paramNumber(const json& params, const char* name, double& out, RpcError& err, bool required) {
  json::const_iterator it;
  if (missing(params, name, err, required, it)) return !required;
  if (!it->is_number()) return wrongType(err, name, "a number");
  out = it->get<double>();
  return true;
}
bool paramInt(const json& params, const char* name, int64_t& out, RpcError& err, bool required) {
  json::const_iterator it;
  if (missing(params, name, err, required, it)) return !required;
  if (!it->is_number_integer()) return wrongType(err, name, "an integer");
  out = it->get<int64_t>();
  return true;
}
bool paramBool(const json& params, const char* name, bool& out, RpcError& err, bool required) {
  json::const_iterator it;
  if (missing(params, name, err, required, it)) return !required;
  if (!it->is_boolean()) return wrongType(err, name, "a boolean");
  out = it->get<bool>();
  return true;
}
bool paramStrings(const json& params, const char* name, std::vector<std::string>& out, RpcError& err, bool required) {
  json::const_iterator it;
  if (missing(params, name, err, required, it)) return !required;
  if (!it->is_array()) return wrongType(err, name, "an array of strings");
  out.clear();
  for (const auto& e : *it) {
    if (!e.is_string()) return wrongType(err, name, "an array of strings");
    out.push_back(e.get<std::string>());
  }
  return true;
}

bool secretEquals(std::string_view a, std::string_view b) {
  unsigned char diff = a.size() == b.size() ? 0 : 1;
  const std::size_t n = a.size() < b.size() ? a.size() : b.size();
  // Compare over the expected length (b) whatever the input; the loop does not exit early.
  for (std::size_t i = 0; i < b.size(); ++i) {
    const unsigned char x = i < n ? static_cast<unsigned char>(a[i]) : 0;
    diff |= static_cast<unsigned char>(x ^ static_cast<unsigned char>(b[i]));
  }
  return diff == 0;
}

}  // namespace labseq::server
