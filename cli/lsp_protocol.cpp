#include "cli/lsp_protocol.hpp"

#include <cerrno>
#include <poll.h>
#include <unistd.h>

namespace labseq::cli::lsp {

namespace {

bool startsWithNoCase(std::string_view s, std::string_view prefix) {
  if (s.size() < prefix.size()) return false;
  for (std::size_t i = 0; i < prefix.size(); ++i)
    if (std::tolower(static_cast<unsigned char>(s[i])) != std::tolower(static_cast<unsigned char>(prefix[i]))) return false;
  return true;
}

}  // namespace

bool MessageReader::framed(std::size_t& bodyStart, std::size_t& bodyLength, std::string& why, bool& malformed) {
  malformed = false;
  std::size_t end = buf_.find("\r\n\r\n");
  if (end == std::string::npos) {
    if (buf_.size() > 8192) {
      why = "a header block longer than 8192 bytes without its empty line";
      buf_.clear();
      malformed = true;
    }
    return false;
  }
  bool haveLength = false;
  std::size_t pos = 0;
  while (pos < end) {
    std::size_t eol = buf_.find("\r\n", pos);
    std::string_view line(buf_.data() + pos, eol - pos);
    if (startsWithNoCase(line, "Content-Length:")) {
      std::string_view v = line.substr(15);
      while (!v.empty() && v.front() == ' ') v.remove_prefix(1);
      std::size_t n = 0;
      bool digits = !v.empty();
      for (char c : v) digits = digits && c >= '0' && c <= '9', n = n * 10 + static_cast<std::size_t>(c - '0');
      if (!digits || v.size() > 9) {
        why = "Content-Length is not a number: '" + std::string(line) + "'";
        buf_.erase(0, end + 4);
        malformed = true;
        return false;
      }
      bodyLength = n;
      haveLength = true;
    }
    pos = eol + 2;
  }
  if (!haveLength) {
    why = "a header block without Content-Length";
    buf_.erase(0, end + 4);
    malformed = true;
    return false;
  }
  bodyStart = end + 4;
  return buf_.size() >= bodyStart + bodyLength;
}

MessageReader::Status MessageReader::next(json& out, int timeoutMs, std::string& why) {
  for (;;) {
    std::size_t start = 0, length = 0;
    bool malformed = false;
    if (framed(start, length, why, malformed)) {
      std::string_view body(buf_.data() + start, length);
      out = json::parse(body, nullptr, false);
      buf_.erase(0, start + length);
      if (out.is_discarded()) {
        why = "the body is not JSON";
        return Status::Malformed;
      }
      return Status::Message;
    }
    if (malformed) return Status::Malformed;
    pollfd p{fd_, POLLIN, 0};
    int ready = ::poll(&p, 1, timeoutMs);
    if (ready < 0 && errno == EINTR) continue;
    if (ready == 0) return Status::Timeout;
    char chunk[65536];
    ssize_t n = ::read(fd_, chunk, sizeof chunk);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return Status::Closed;
    buf_.append(chunk, static_cast<std::size_t>(n));
  }
}

bool writeMessage(int fd, const json& message) {
  std::string body = message.dump(-1, ' ', false, json::error_handler_t::replace);
  std::string data = "Content-Length: " + std::to_string(body.size()) + "\r\n\r\n" + body;
  std::size_t done = 0;
  while (done < data.size()) {
    ssize_t n = ::write(fd, data.data() + done, data.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return false;
    done += static_cast<std::size_t>(n);
  }
  return true;
}

}  // namespace labseq::cli::lsp
