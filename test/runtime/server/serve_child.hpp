#pragma once
// `labseq serve` as a child process of the test (the labseq program, LABSEQ_BIN), its token, and
// shell commands with their output. Run from the repository root.
#include <doctest/doctest.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fcntl.h>
#include <filesystem>
#include <fstream>
#include <regex>
#include <signal.h>
#include <string>
#include <thread>
#include <sys/wait.h>
#include <unistd.h>
#include <vector>

namespace labseq::test {

struct Child {
  pid_t pid = -1;
  uint16_t port = 0;
  std::string output;
};

// `labseq state init` of dir/lab.journal, unless it exists (a restart reuses it).
inline void initJournal(const std::string& dir) {
  if (std::filesystem::exists(dir + "/lab.journal")) return;
  const std::string cmd = std::string(LABSEQ_BIN) + " state init --db scripts --db stdlib --journal " + dir + "/lab.journal >/dev/null";
  REQUIRE_MESSAGE(std::system(cmd.c_str()) == 0, cmd);
}

// Starts `labseq serve --plain --port 0 ...` and reads the port from its first line.
inline Child spawnServer(const std::string& dir, const std::vector<std::string>& extra) {
  initJournal(dir);
  int out[2];
  REQUIRE(::pipe(out) == 0);
  std::vector<std::string> args = {LABSEQ_BIN, "serve", "--plain", "--port", "0", "--sila-port", "0", "--db", "scripts", "--db", "stdlib",
                                   "--journal", dir + "/lab.journal", "--token-file", dir + "/token"};
  args.insert(args.end(), extra.begin(), extra.end());
  Child c;
  c.pid = ::fork();
  REQUIRE(c.pid >= 0);
  if (c.pid == 0) {
    ::dup2(out[1], 1);
    int err = ::open((dir + "/serve.err").c_str(), O_WRONLY | O_CREAT | O_APPEND, 0600);
    ::dup2(err, 2);
    ::close(out[0]);
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    ::execv(argv[0], argv.data());
    ::_exit(127);
  }
  ::close(out[1]);
  std::string line;
  char ch;
  auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (std::chrono::steady_clock::now() < deadline && ::read(out[0], &ch, 1) == 1 && ch != '\n') line += ch;
  ::close(out[0]);
  c.output = line;
  std::smatch m;
  if (std::regex_search(line, m, std::regex("listening on 127\\.0\\.0\\.1:([0-9]+)"))) c.port = static_cast<uint16_t>(std::stoi(m[1]));
  return c;
}

inline std::string readToken(const std::string& dir) {
  std::ifstream f(dir + "/token");
  std::string t;
  std::getline(f, t);
  return t;
}

inline void stopChild(Child& c, int sig = SIGTERM) {
  if (c.pid <= 0) return;
  ::kill(c.pid, sig);
  int status = 0;
  ::waitpid(c.pid, &status, 0);
  c.pid = -1;
}

inline std::string run(const std::string& cmd) {
  std::string out;
  FILE* p = ::popen(cmd.c_str(), "r");
  if (!p) return out;
  char buf[4096];
  std::size_t n;
  while ((n = std::fread(buf, 1, sizeof buf, p)) > 0) out.append(buf, n);
  ::pclose(p);
  return out;
}


// tmux: a terminal for the REPL; capture is what the pane shows.
inline std::string tmux(const std::string& args) { return run("tmux " + args + " 2>&1"); }
inline std::string capture(const std::string& session) { return tmux("capture-pane -p -J -S -200 -t " + session); }
inline bool waitFor(const std::string& session, const std::string& text, double seconds, std::size_t after = 0) {
  auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (std::chrono::steady_clock::now() < deadline) {
    std::string s = capture(session);
    if (s.find(text, std::min(after, s.size())) != std::string::npos) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  return false;
}

}  // namespace labseq::test
