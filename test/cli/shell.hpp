#pragma once
// The CLI tests run labseq as a user would: a shell command, stdin not a terminal, stdout and
// stderr read together, the exit code.
#include <doctest/doctest.h>

#include <sys/wait.h>

#include <cstdio>
#include <string>

namespace cli_test {

struct Ran {
  int exit = -1;
  std::string output;  // stdout and stderr
};

// The command as it is, stdin whatever it says (a pipe into `script` gives it a terminal).
inline Ran run(const std::string& command) {
  Ran r;
  FILE* p = ::popen((command + " 2>&1").c_str(), "r");
  REQUIRE(p != nullptr);
  char buf[4096];
  std::size_t n;
  while ((n = std::fread(buf, 1, sizeof buf, p)) > 0) r.output.append(buf, n);
  const int status = ::pclose(p);
  r.exit = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

// The command with stdin not a terminal, as the CLI tests mostly want.
inline Ran shell(const std::string& command) { return run(command + " </dev/null"); }

inline bool has(const Ran& r, const std::string& text) { return r.output.find(text) != std::string::npos; }

}  // namespace cli_test
