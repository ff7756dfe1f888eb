#pragma once
// For the server benchmarks: an in-process server (the test Rig: fake robot, the test scripts)
// in a forked child, so that its resident memory is measured apart from the clients' threads.
// Fork before any thread is started. Run from the repository root.
#include <csignal>
#include <cstdio>
#include <fstream>
#include <functional>
#include <string>
#include <sys/wait.h>
#include <unistd.h>

#include "test/runtime/server/fixture.hpp"

namespace labseq::test {

struct ChildServer {
  pid_t pid = -1;
  uint16_t port = 0;
  std::string token;
  int control = -1;  // closing it stops the child

  // False with `why` when the child could not start its server.
  bool start(const std::string& name, std::string& why, const std::function<void(server::ServerOptions&)>& tune = {},
             bool plain = true, std::string cert = {}, std::string key = {}) {
    int up[2], down[2];
    if (::pipe(up) != 0 || ::pipe(down) != 0) return why = "pipe failed", false;
    pid = ::fork();
    if (pid < 0) return why = "fork failed", false;
    if (pid == 0) {
      ::close(up[0]);
      ::close(down[1]);
      std::string line;
      try {
        Rig rig(name, 0.01, {"test/runtime/server/scripts"}, plain, cert, key, [&](server::ServerOptions& so) {
          so.log = [](const std::string&) {};
          if (tune) tune(so);
        });
        line = std::to_string(rig.srv->port()) + " " + rig.token + "\n";
        if (::write(up[1], line.data(), line.size()) < 0) ::_exit(1);
        char c;
        while (::read(down[0], &c, 1) > 0) {
        }
      } catch (const std::exception& e) {
        line = std::string("0 ") + e.what() + "\n";
        if (::write(up[1], line.data(), line.size()) < 0) ::_exit(1);
        ::_exit(1);
      }
      ::_exit(0);
    }
    ::close(up[1]);
    ::close(down[0]);
    control = down[1];
    std::string line;
    char c;
    while (::read(up[0], &c, 1) == 1 && c != '\n') line += c;
    ::close(up[0]);
    auto sp = line.find(' ');
    port = static_cast<uint16_t>(std::atoi(line.substr(0, sp).c_str()));
    token = sp == std::string::npos ? std::string() : line.substr(sp + 1);
    if (port == 0) return why = "the server did not start: " + token, false;
    return true;
  }
  // The child's resident set in MiB (VmRSS).
  double rssMiB() const {
    std::ifstream f("/proc/" + std::to_string(pid) + "/status");
    std::string k;
    while (f >> k) {
      if (k == "VmRSS:") {
        double kb = 0;
        f >> kb;
        return kb / 1024;
      }
      f.ignore(1 << 12, '\n');
    }
    return -1;
  }
  ~ChildServer() {
    if (control >= 0) ::close(control);
    if (pid > 0) {
      int st = 0;
      ::waitpid(pid, &st, 0);
    }
  }
};

}  // namespace labseq::test
