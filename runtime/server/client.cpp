#include "runtime/server/client.hpp"

#include <cerrno>
#include <chrono>
#include <cstring>
#include <netdb.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <openssl/err.h>
#include <openssl/ssl.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

namespace labseq::server {

Client::~Client() { close(); }

void Client::close() {
  if (ssl_) {
    SSL_shutdown(static_cast<SSL*>(ssl_));
    SSL_free(static_cast<SSL*>(ssl_));
    ssl_ = nullptr;
  }
  if (sslCtx_) {
    SSL_CTX_free(static_cast<SSL_CTX*>(sslCtx_));
    sslCtx_ = nullptr;
  }
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
}

bool Client::connect(const std::string& host, uint16_t port, std::string& why, const ClientTls& tls) {
  close();
  addrinfo hints{};
  hints.ai_socktype = SOCK_STREAM;
  addrinfo* res = nullptr;
  int rc = ::getaddrinfo(host.c_str(), std::to_string(port).c_str(), &hints, &res);
  if (rc != 0) {
    why = "cannot resolve '" + host + "': " + gai_strerror(rc);
    return false;
  }
  for (addrinfo* a = res; a; a = a->ai_next) {
    int fd = ::socket(a->ai_family, a->ai_socktype | SOCK_CLOEXEC, a->ai_protocol);
    if (fd < 0) continue;
    if (::connect(fd, a->ai_addr, a->ai_addrlen) == 0) {
      fd_ = fd;
      break;
    }
    why = std::string("cannot connect: ") + std::strerror(errno);
    ::close(fd);
  }
  ::freeaddrinfo(res);
  if (fd_ < 0) {
    if (why.empty()) why = "cannot connect to " + host;
    return false;
  }
  int one = 1;
  ::setsockopt(fd_, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
  if (tls.enabled) {
    SSL_CTX* ctx = SSL_CTX_new(TLS_client_method());
    sslCtx_ = ctx;
    SSL_CTX_set_min_proto_version(ctx, TLS1_2_VERSION);
    if (tls.verify) {
      if (tls.caFile.empty() ? SSL_CTX_set_default_verify_paths(ctx) != 1 : SSL_CTX_load_verify_locations(ctx, tls.caFile.c_str(), nullptr) != 1) {
        why = "cannot load the CA file '" + tls.caFile + "'";
        close();
        return false;
      }
      SSL_CTX_set_verify(ctx, SSL_VERIFY_PEER, nullptr);
    }
    SSL* ssl = SSL_new(ctx);
    ssl_ = ssl;
    SSL_set_fd(ssl, fd_);
    SSL_set_tlsext_host_name(ssl, host.c_str());
    if (tls.verify) SSL_set1_host(ssl, host.c_str());
    if (SSL_connect(ssl) != 1) {
      char buf[256];
      ERR_error_string_n(ERR_get_error(), buf, sizeof buf);
      why = std::string("TLS handshake failed: ") + buf;
      close();
      return false;
    }
  }
  reader_ = FrameReader(64u << 20);
  notes_.clear();
  return true;
}

bool Client::sendRaw(const std::string& bytes, std::string& why) {
  std::size_t off = 0;
  while (off < bytes.size()) {
    ssize_t n;
    if (ssl_) n = SSL_write(static_cast<SSL*>(ssl_), bytes.data() + off, static_cast<int>(bytes.size() - off));
    else n = ::send(fd_, bytes.data() + off, bytes.size() - off, MSG_NOSIGNAL);
    if (n <= 0) {
      if (!ssl_ && n < 0 && errno == EINTR) continue;
      why = "send failed (connection closed)";
      return false;
    }
    off += static_cast<std::size_t>(n);
  }
  return true;
}

bool Client::readSome(double timeout, std::string& why) {
  char buf[65536];
  if (!(ssl_ && SSL_pending(static_cast<SSL*>(ssl_)) > 0)) {
    pollfd p{fd_, POLLIN, 0};
    int rc = ::poll(&p, 1, static_cast<int>(timeout * 1000));
    if (rc == 0) {
      why = "timeout";
      return false;
    }
    if (rc < 0) {
      why = errno == EINTR ? "timeout" : std::strerror(errno);  // a signal (Ctrl-C): the caller looks at its flag
      return false;
    }
  }
  ssize_t n = ssl_ ? SSL_read(static_cast<SSL*>(ssl_), buf, sizeof buf) : ::recv(fd_, buf, sizeof buf, 0);
  if (n <= 0) {
    why = "connection closed by the server";
    return false;
  }
  reader_.feed(buf, static_cast<std::size_t>(n));
  return true;
}

bool Client::readMessage(json& message, double timeout, std::string& why) {
  if (fd_ < 0) {
    why = "not connected";
    return false;
  }
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout);
  std::string text;
  for (;;) {
    auto r = reader_.next(text);
    if (r == FrameReader::Result::Frame) {
      message = json::parse(text, nullptr, false);
      if (message.is_discarded()) {
        why = "the server sent invalid JSON";
        return false;
      }
      return true;
    }
    if (r != FrameReader::Result::NeedMore) {
      why = "bad frame from the server";
      return false;
    }
    double left = std::chrono::duration<double>(deadline - std::chrono::steady_clock::now()).count();
    if (left <= 0) {
      why = "timeout";
      return false;
    }
    if (!readSome(left, why)) return false;
  }
}

bool Client::next(json& message, double timeout, std::string& why) {
  if (!notes_.empty()) {
    message = std::move(notes_.front());
    notes_.pop_front();
    return true;
  }
  return readMessage(message, timeout, why);
}

bool Client::call(const std::string& method, const json& params, json& response, std::string& why, double timeout) {
  const int64_t id = nextId_++;
  json req = {{"jsonrpc", "2.0"}, {"id", id}, {"method", method}, {"params", params.is_null() ? json::object() : params}};
  // text from a file or a caller need not be UTF-8: its bad bytes go as U+FFFD, not an exception
  // (the REPL refuses a typed line that is not UTF-8 before it gets here)
  if (!sendRaw(frame(req.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace)), why)) return false;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout);
  for (;;) {
    double left = std::chrono::duration<double>(deadline - std::chrono::steady_clock::now()).count();
    if (left <= 0) {
      why = "timeout waiting for the reply to " + method;
      return false;
    }
    json msg;
    if (!readMessage(msg, left, why)) return false;
    if (msg.contains("id") && msg["id"] == id) {
      response = std::move(msg);
      return true;
    }
    if (msg.contains("method")) notes_.push_back(std::move(msg));
    else if (msg.contains("id") && msg["id"].is_null() && msg.contains("error")) {  // the server's error without an id (framing)
      response = std::move(msg);
      return true;
    }
  }
}

bool Client::login(const std::string& token, std::string& why, bool lock, double lockTimeout) {
  json r;
  if (!call("auth", {{"token", token}}, r, why)) return false;
  if (r.contains("error")) {
    why = r["error"].value("message", "auth failed");
    return false;
  }
  if (!lock) return true;
  if (!call("lock.acquire", {{"timeout", lockTimeout}}, r, why)) return false;
  if (r.contains("error")) {
    why = r["error"].value("message", "lock refused");
    return false;
  }
  return true;
}

}  // namespace labseq::server
