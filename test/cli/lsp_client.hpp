#pragma once
// A minimal LSP client for tests and the benchmark: runs `labseq lsp ARGS...` as a child process
// over pipes and speaks framed JSON-RPC to it.
#include <chrono>
#include <csignal>
#include <fcntl.h>
#include <nlohmann/json.hpp>
#include <poll.h>
#include <stdexcept>
#include <string>
#include <sys/wait.h>
#include <unistd.h>
#include <vector>

namespace labseq::test {

using json = nlohmann::json;

class LspClient {
 public:
  explicit LspClient(std::vector<std::string> args, const std::string& cwd = {}) {
    int in[2], out[2];
    if (::pipe(in) != 0 || ::pipe(out) != 0) throw std::runtime_error("pipe failed");
    pid_ = ::fork();
    if (pid_ < 0) throw std::runtime_error("fork failed");
    if (pid_ == 0) {
      ::dup2(in[0], 0);
      ::dup2(out[1], 1);
      ::close(in[1]);
      ::close(out[0]);
      if (!cwd.empty() && ::chdir(cwd.c_str()) != 0) ::_exit(126);
      std::vector<char*> argv;
      for (auto& a : args) argv.push_back(a.data());
      argv.push_back(nullptr);
      ::execv(argv[0], argv.data());
      ::_exit(127);
    }
    ::close(in[0]);
    ::close(out[1]);
    to_ = in[1];
    from_ = out[0];
  }
  pid_t pid() const { return pid_; }  // the server's process (-1 once it has ended)
  ~LspClient() {
    if (to_ >= 0) ::close(to_);
    if (pid_ > 0) {
      ::kill(pid_, SIGTERM);
      ::waitpid(pid_, nullptr, 0);
    }
    if (from_ >= 0) ::close(from_);
  }
  LspClient(const LspClient&) = delete;
  LspClient& operator=(const LspClient&) = delete;

  void sendRaw(const std::string& bytes) {
    std::size_t done = 0;
    while (done < bytes.size()) {
      ssize_t n = ::write(to_, bytes.data() + done, bytes.size() - done);
      if (n <= 0) throw std::runtime_error("the server closed its input");
      done += static_cast<std::size_t>(n);
    }
  }
  void send(const json& message) {
    std::string body = message.dump();
    sendRaw("Content-Length: " + std::to_string(body.size()) + "\r\n\r\n" + body);
  }
  int request(const std::string& method, const json& params) {
    int id = ++lastId_;
    send({{"jsonrpc", "2.0"}, {"id", id}, {"method", method}, {"params", params}});
    return id;
  }
  void notify(const std::string& method, const json& params) { send({{"jsonrpc", "2.0"}, {"method", method}, {"params", params}}); }

  // The next message, or null after the timeout or at the end of the stream.
  json next(std::chrono::milliseconds timeout = std::chrono::seconds(20)) {
    auto deadline = std::chrono::steady_clock::now() + timeout;
    for (;;) {
      std::size_t end = buf_.find("\r\n\r\n");
      if (end != std::string::npos) {
        std::size_t at = buf_.find("Content-Length: ");
        std::size_t length = std::stoul(buf_.substr(at + 16, end - at - 16));
        if (buf_.size() >= end + 4 + length) {
          json m = json::parse(buf_.substr(end + 4, length));
          buf_.erase(0, end + 4 + length);
          return m;
        }
      }
      auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now()).count();
      if (left <= 0) return nullptr;
      pollfd p{from_, POLLIN, 0};
      if (::poll(&p, 1, static_cast<int>(left)) <= 0) continue;
      char chunk[65536];
      ssize_t n = ::read(from_, chunk, sizeof chunk);
      if (n <= 0) return nullptr;
      buf_.append(chunk, static_cast<std::size_t>(n));
    }
  }
  // Reads until the reply to `id` (other messages are kept in `seen`); null on timeout.
  json reply(int id) {
    for (;;) {
      json m = next();
      if (m.is_null()) return m;
      if (m.contains("id") && m["id"] == id && !m.contains("method")) return m;
      seen.push_back(std::move(m));
    }
  }
  json call(const std::string& method, const json& params) { return reply(request(method, params)); }
  // Reads until a publishDiagnostics for `uri` (or one already seen); its params, or null.
  json diagnosticsFor(const std::string& uri, std::chrono::milliseconds timeout = std::chrono::seconds(20)) {
    for (auto it = seen.begin(); it != seen.end(); ++it)
      if (isDiagnosticsFor(*it, uri)) {
        json p = (*it)["params"];
        seen.erase(it);
        return p;
      }
    for (;;) {
      json m = next(timeout);
      if (m.is_null()) return m;
      if (isDiagnosticsFor(m, uri)) return m["params"];
      seen.push_back(std::move(m));
    }
  }
  // Waits for the child to end; its exit status, or -1 if it is still running after the timeout.
  int wait(std::chrono::milliseconds timeout = std::chrono::seconds(20)) {
    auto deadline = std::chrono::steady_clock::now() + timeout;
    while (std::chrono::steady_clock::now() < deadline) {
      int status = 0;
      if (::waitpid(pid_, &status, WNOHANG) == pid_) {
        pid_ = -1;
        return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
      }
      ::usleep(10000);
    }
    return -1;
  }
  void closeInput() {
    ::close(to_);
    to_ = -1;
  }

  std::vector<json> seen;

 private:
  static bool isDiagnosticsFor(const json& m, const std::string& uri) {
    return m.value("method", "") == "textDocument/publishDiagnostics" && m["params"]["uri"] == uri;
  }
  pid_t pid_ = -1;
  int to_ = -1, from_ = -1;
  int lastId_ = 0;
  std::string buf_;
};

inline std::string fileUri(const std::string& path) { return "file://" + path; }

}  // namespace labseq::test
