// labseq repl: an interactive line for the robot (docs/repl.md). Every typed line is checked like a
// script (wrapped in a temporary function and compiled against the database) before it runs;
// single commands and calls run at once. Locally it runs the simulated lab in-process (behind
// an in-process loopback server); with --connect it drives a running `labseq serve`.
#include <algorithm>
#include <atomic>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <editline/readline.h>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <unistd.h>

#include "cli/commands.hpp"
#include "lang/diagnostics.hpp"
#include "runtime/server/auth.hpp"
#include "runtime/server/client.hpp"
#include "runtime/server/local.hpp"
#include "runtime/server/server.hpp"

namespace labseq::cli {

namespace {

constexpr double kLockTimeout = 60;  // s without a call before the REPL's control lock lapses

using server::json;

std::atomic<bool> gInterrupted{false};
void onSigint(int) { gInterrupted = true; }

std::vector<std::string> gFirstWords, gNames;  // completion
std::vector<std::string> gColon = {":help", ":quit", ":state", ":set", ":lint", ":step", ":speed", ":functions", ":invoke",
                                   ":journal", ":estop", ":reset", ":reload", ":pause", ":resume"};

char* generator(const char* text, int state) {
  static std::size_t index;
  static std::vector<const std::vector<std::string>*> lists;
  if (state == 0) {
    index = 0;
    lists.clear();
    std::string before(rl_line_buffer, static_cast<std::size_t>(std::max(0, rl_point)));
    std::size_t start = before.find_first_not_of(" \t");
    bool first = start == std::string::npos || before.find_first_of(" \t", start) == std::string::npos;
    if (first) {
      lists.push_back(&gFirstWords);
      lists.push_back(&gColon);
    } else {
      lists.push_back(&gNames);
    }
  }
  const std::size_t n = std::strlen(text);
  std::size_t seen = 0;
  for (auto* l : lists) {
    for (const auto& w : *l) {
      if (seen++ < index) continue;
      ++index;
      if (w.compare(0, n, text) == 0) return ::strdup(w.c_str());
    }
  }
  return nullptr;
}

char** complete(const char* text, int, int) {
  rl_attempted_completion_over = 1;
  return rl_completion_matches(text, generator);
}

struct Repl {
  server::Client client;
  double speed = 1;
  bool stepMode = false;
  std::string error;

  // The control lock is held with a short timeout (kLockTimeout): a REPL left idle, or one that
  // ended without :quit, does not lock process control out for long. A call refused because the
  // lock lapsed takes it again and is retried once.
  bool call(const std::string& method, const json& params, json& r) {
    if (!client.call(method, params, r, error, 60)) {
      std::cout << "error: " << error << "\n";
      return false;
    }
    if (r.contains("error") && r["error"].value("code", 0) == server::code::kLockRequired && relock()) {
      if (!client.call(method, params, r, error, 60)) {
        std::cout << "error: " << error << "\n";
        return false;
      }
    }
    if (r.contains("error")) {
      printError(r["error"]);
      return false;
    }
    return true;
  }

  bool relock() {
    json r;
    return client.call("lock.acquire", {{"timeout", kLockTimeout}}, r, error, 10) && !r.contains("error");
  }

  void releaseLock() {
    json r;
    (void)client.call("lock.release", json::object(), r, error, 5);
  }

  void loadNames() {
    json r;
    if (!client.call("describe", {}, r, error) || !r.contains("result")) return;
    const json& d = r["result"];
    gFirstWords = {"call", "callif", "checkstate", "newtrsf", "settrsf", "multtrsf"};
    for (const auto& c : d["commands"]) {
      std::string name = c["name"];
      std::string first = name.substr(0, name.find(' '));
      if (std::find(gFirstWords.begin(), gFirstWords.end(), first) == gFirstWords.end()) gFirstWords.push_back(first);
      if (name.find(' ') != std::string::npos) gNames.push_back(name.substr(name.find(' ') + 1));
    }
    for (const char* k : {"devices", "transforms", "colors", "functions"})
      for (const auto& n : d[k]) gNames.push_back(n);
    for (const char* k : {"FREE", "FULL", "TRANS", "ROT", "CTRL", "ABORT", "inv"}) gNames.push_back(k);
    std::sort(gFirstWords.begin(), gFirstWords.end());
    std::sort(gNames.begin(), gNames.end());
    gNames.erase(std::unique(gNames.begin(), gNames.end()), gNames.end());
  }

  static void printDiagnostics(const json& diags, const std::string& typed) {
    for (const auto& d : diags) {
      std::string file = d.value("file", "");
      bool repl = file.find("repl.seq") != std::string::npos;
      if (!repl) std::cout << file << ":" << d.value("line", 0) << ":" << d.value("column", 0) << ": ";
      std::cout << d.value("severity", "error") << ": " << d.value("message", "") << "\n";
      if (repl && !typed.empty()) {
        std::cout << "  " << typed << "\n  " << std::string(static_cast<std::size_t>(std::max(1, d.value("column", 1)) - 1), ' ') << "^\n";
      }
    }
  }

  void printError(const json& e, const std::string& typed = {}) {
    int code = e.value("code", 0);
    std::cout << "error " << code << ": " << e.value("message", "") << "\n";
    if (!e.contains("data") || !e["data"].is_object()) return;
    const json& d = e["data"];
    if (d.contains("diagnostics")) printDiagnostics(d["diagnostics"], typed);
    if (d.contains("device")) std::cout << "  device " << d.value("device", "") << ", command '" << d.value("command", "") << "'\n";
    if (d.contains("failures"))
      for (const auto& f : d["failures"])
        std::cout << "  " << f.value("attribute", "") << " is " << f.value("value", "") << ", required " << f.value("required", "") << "\n";
    auto list = [&](const char* key, const char* label) {
      if (!d.contains(key) || !d[key].is_array() || d[key].empty()) return;
      std::cout << "  " << label;
      for (const auto& v : d[key]) std::cout << " " << v.get<std::string>();
      std::cout << "\n";
    };
    list("unknown_attributes", "unknown now (set with :set once you have looked):");
    list("reestablished", "re-established from the robot's sensors:");
    if (d.contains("line") && d.value("function", "") != "__repl")
      std::cout << "  at " << d.value("function", "") << " (" << d.value("file", "") << ":" << d.value("line", 0) << "): " << d.value("source", "") << "\n";
  }

  // Waits for the end of an execution; Ctrl-C aborts it (controlled stop), not the REPL.
  void wait(int64_t id, const std::string& typed) {
    uint32_t lastStep = 0;
    uint64_t prompted = 0;  // the pause (progress.pause) last prompted: a progress sent before our resume repeats it
    for (;;) {
      if (gInterrupted.exchange(false)) {
        std::cout << "^C: stopping the motion (controlled stop)\n";
        json r;
        call("abort", {{"reason", "Ctrl-C in the REPL"}}, r);
      }
      json m;
      if (!client.next(m, 0.1, error)) {
        if (error == "timeout") continue;
        std::cout << "error: " << error << "\n";
        return;
      }
      std::string method = m.value("method", "");
      if (method == "progress") {
        const json& p = m["params"];
        uint32_t step = p.value("step", 0u), steps = p.value("steps", 0u);
        const uint64_t pause = p.value("pause", uint64_t{0});
        if (p.value("status", "") == "paused" && stepMode && pause != prompted) {
          prompted = pause;
          std::cout << "paused at " << p.value("current", "") << " line " << p.value("line", 0) << " (Enter: next statement, c: continue, a: abort)\n";
          char* l = readline("step> ");
          std::string s = l ? l : "a";
          std::free(l);
          json r;
          if (s == "a") call("abort", {{"reason", "aborted while stepping"}}, r);
          else {
            if (s == "c") {
              call("step", {{"on", false}}, r);
              stepMode = false;
            }
            call("resume", {}, r);
          }
          continue;
        }
        if (steps > 1 && step != lastStep && p.contains("action")) {
          lastStep = step;
          std::cout << "  [" << step << "/" << steps << "] " << p.value("action", "");
          if (p["remaining_s"].is_number()) std::cout << "  (about " << static_cast<int>(p["remaining_s"].get<double>() + 0.5) << " s left)";
          std::cout << "\n";
        }
      } else if (method == "execution" && m["params"].value("execution", json(0)) == id) {
        const json& x = m["params"];
        std::string st = x.value("status", "");
        if (st == "running" || st == "paused") continue;
        if (st == "finished") {
          char buf[64];
          std::snprintf(buf, sizeof buf, "%.2f", x.value("elapsed_s", 0.0));
          std::cout << "ok (" << buf << " s)\n";
        } else {
          std::cout << st << "\n";
          if (x.contains("error")) printError(x["error"], typed);
        }
        return;
      } else if (method == "notice") {
        const json& n = m["params"];
        std::cout << (n.value("source", "") == "script" ? "message: " : "NOTICE: ") << n.value("text", "") << "\n";
      } else if (method == "lock.lapsed") {
        std::cout << "note: the control lock lapsed\n";
      }
    }
  }

  void runLine(const std::string& line) {
    json r;
    if (!client.call("exec", {{"source", line}, {"speed", speed}}, r, error, 60)) {
      std::cout << "error: " << error << "\n";
      return;
    }
    if (r.contains("error") && r["error"].value("code", 0) == server::code::kLockRequired && relock() &&
        !client.call("exec", {{"source", line}, {"speed", speed}}, r, error, 60)) {
      std::cout << "error: " << error << "\n";
      return;
    }
    if (r.contains("error")) return printError(r["error"], line);
    wait(r["result"]["execution"].get<int64_t>(), line);
  }

  void colon(const std::string& line) {
    std::istringstream in(line);
    std::string cmd, arg;
    in >> cmd;
    std::vector<std::string> args;
    while (in >> arg) args.push_back(arg);
    json r;
    if (cmd == ":help") {
      std::cout << "Type a script statement (mobile forward 0.1m, move tray*grip, call HoldTubePipette, ...): it is checked, then run.\n"
                   ":state             the live state and what runs\n"
                   ":set A=V reason    set an attribute (operator override, journaled)\n"
                   ":lint [FILE]       check FILE (or the whole database)\n"
                   ":step [on|off]     pause after every statement (Enter runs the next)\n"
                   ":speed [SCALE]     speed scale for typed lines, 0 < SCALE <= 1\n"
                   ":functions         the functions with their REQUIRES and CHANGES\n"
                   ":invoke F [ARGS]   invoke a function (as the operator: functions without a checkstate too)\n"
                   ":journal [N]       the last N journal records\n"
                   ":estop / :reset    emergency stop (latched) / reset it\n"
                   ":reload            re-read the script database\n"
                   ":quit              leave (Ctrl-D too); Ctrl-C stops a motion, not the REPL\n";
    } else if (cmd == ":quit" || cmd == ":q" || cmd == ":exit") {
      throw 0;
    } else if (cmd == ":set") {
      // :set ATTR=VALUE reason...
      const std::size_t eq = args.empty() ? std::string::npos : args[0].find('=');
      if (eq == std::string::npos || args.size() < 2) {
        std::cout << "usage: :set ATTRIBUTE=VALUE reason (VALUE may be unknown; the reason is journaled)\n";
        return;
      }
      std::string reason;
      for (std::size_t i = 1; i < args.size(); ++i) reason += (i > 1 ? " " : "") + args[i];
      if (!call("state.set", {{"attribute", args[0].substr(0, eq)}, {"value", args[0].substr(eq + 1)}, {"reason", reason}}, r)) return;
      std::cout << args[0] << " (journaled)\n";
    } else if (cmd == ":state") {
      if (!args.empty()) {
        std::cout << "error: :state shows the state; set an attribute with :set ATTRIBUTE=VALUE reason\n";
        return;
      }
      if (!call("status", {}, r)) return;
      const json& s = r["result"];
      std::cout << "state: " << s.value("state", "") << (s.value("estop", false) ? " (emergency stop latched)" : "") << "\n";
      for (auto& [k, v] : s["attributes"].items()) std::cout << "  " << k << "=" << v.get<std::string>() << "\n";
      std::cout << "  speed scale " << speed << ", step mode " << (stepMode ? "on" : "off") << "\n";
    } else if (cmd == ":lint") {
      std::string source, path;
      if (!args.empty()) {
        path = args[0];
        std::ifstream f(path);
        if (!f) {
          std::cout << "error: cannot read '" << path << "'\n";
          return;
        }
        std::stringstream ss;
        ss << f.rdbuf();
        source = ss.str();
      }
      if (!call("lint", {{"source", source}, {"path", path}}, r)) return;
      printDiagnostics(r["result"]["diagnostics"], {});
      std::cout << (r["result"].value("ok", false) ? "ok" : "errors") << ": " << r["result"].value("errors", 0) << " errors, "
                << r["result"].value("warnings", 0) << " warnings\n";
    } else if (cmd == ":step") {
      bool on = args.empty() ? !stepMode : args[0] == "on";
      if (call("step", {{"on", on}}, r)) stepMode = on;
      std::cout << "step mode " << (stepMode ? "on" : "off") << "\n";
    } else if (cmd == ":speed") {
      if (!args.empty()) {
        double s = std::atof(args[0].c_str());
        if (!(s > 0 && s <= 1)) {
          std::cout << "error: the speed scale must be in (0, 1]\n";
          return;
        }
        speed = s;
      }
      std::cout << "speed scale " << speed << "\n";
    } else if (cmd == ":functions") {
      if (!call("functions.list", {}, r)) return;
      for (const auto& f : r["result"]["functions"]) {
        std::cout << f.value("name", "");
        if (!f["params"].empty()) {
          std::cout << "(";
          bool first = true;
          for (const auto& p : f["params"]) std::cout << (first ? "" : ", ") << p.value("name", "") << ": " << p.value("kind", ""), first = false;
          std::cout << ")";
        }
        std::cout << "  " << f.value("summary", "") << "\n";
      }
    } else if (cmd == ":invoke") {
      if (args.empty()) {
        std::cout << "usage: :invoke FUNCTION [ARGS...]\n";
        return;
      }
      std::vector<std::string> rest(args.begin() + 1, args.end());
      if (!call("invoke", {{"function", args[0]}, {"args", rest}, {"operator", true}}, r)) return;
      wait(r["result"]["execution"].get<int64_t>(), {});
    } else if (cmd == ":journal") {
      int64_t n = args.empty() ? 20 : std::atoll(args[0].c_str());
      if (!call("journal", {{"limit", std::max<int64_t>(1, n)}}, r)) return;
      for (const auto& rec : r["result"]["records"]) std::cout << rec.value("text", "") << "\n";
    } else if (cmd == ":estop") {
      if (call("estop", {{"reason", "from the REPL"}}, r)) std::cout << "emergency stop latched; :reset to release it\n";
    } else if (cmd == ":reset") {
      if (call("estop.reset", {}, r)) std::cout << "emergency stop reset\n";
    } else if (cmd == ":reload") {
      if (!call("reload", {}, r)) return;
      printDiagnostics(r["result"]["diagnostics"], {});
      std::cout << (r["result"].value("ok", false) ? "reloaded" : "the database has errors") << "\n";
    } else if (cmd == ":pause" || cmd == ":resume") {
      call(cmd.substr(1), {}, r);
    } else {
      std::cout << "unknown command " << cmd << " (:help lists them)\n";
    }
  }
};

}  // namespace

void addRepl(CLI::App& app, int& exitCode) {
  struct Options {
    server::LocalOptions local;
    std::string connect, tokenFile, caFile;
    bool tls = false;
    std::string history;
  };
  auto o = std::make_shared<Options>();
  CLI::App* sub = app.add_subcommand("repl", "Interactive: type script statements and run them at once (docs/repl.md)");
  sub->add_option("--db", o->local.roots, "Script database roots (default: scripts stdlib)");
  sub->add_option("--robot", o->local.robotFile, "Local mode: the robot file (docs/robot.md; default: the simulated lab)");
  sub->add_option("--inventory", o->local.inventoryFile, "Local mode: what the lab holds (docs/robot.md; default: the robot file's, else the built-in lab)");
  sub->add_option("--speed", o->local.speed, "Simulated lab: simulated seconds per wall second (default 1)");
  sub->add_option("--tick", o->local.tick, "Loop period in s (local mode, default 0.01)");
  sub->add_option("--connect", o->connect, "HOST:PORT of a running labseq serve");
  sub->add_option("--token-file", o->tokenFile, "Token file of that server");
  sub->add_flag("--tls", o->tls, "The server speaks TLS");
  sub->add_option("--ca", o->caFile, "CA / certificate file to verify the server with");
  sub->add_option("--history", o->history, "History file (default ~/.labseq_history)");
  sub->callback([o, &exitCode] {
    Repl repl;
    std::unique_ptr<server::LocalLab> lab;
    std::unique_ptr<server::Server> srv;
    std::string why, token, host = "127.0.0.1", scratch;
    uint16_t port = 0;
    if (!o->connect.empty() && !o->local.inventoryFile.empty()) {
      std::cerr << "labseq repl: --inventory is for local mode; a server takes its inventory when it starts (labseq serve --inventory FILE)\n";
      exitCode = 2;
      return;
    }
    if (o->connect.empty()) {
      if (o->local.roots.empty()) o->local.roots = defaultRoots();
      char dir[] = "/tmp/labseq-repl-XXXXXX";
      if (!::mkdtemp(dir)) {
        std::cerr << "labseq repl: cannot create a scratch directory\n";
        exitCode = 2;
        return;
      }
      scratch = dir;
      o->local.scratchDir = scratch + "/lines";
      // The simulated lab starts afresh each time, so its journal does too: the lab's journal is
      // never written by a simulation.
      o->local.journal = scratch + "/simulated.journal";
      o->local.createJournal = true;
      lab = server::openLocalLab(o->local, why);
      if (!lab) {
        std::cerr << "labseq repl: " << why << "\n";
        exitCode = 2;
        return;
      }
      server::ServerOptions so;
      so.port = 0;
      so.plain = true;  // in-process, loopback only, random token that never leaves the process
      so.token = token = server::randomToken();
      so.roots = o->local.roots;
      so.lockTimeout = kLockTimeout;
      so.log = [](const std::string&) {};
      srv = std::make_unique<server::Server>(so, *lab->engine, lab->engine->builtins());
      if (!srv->start(why)) {
        std::cerr << "labseq repl: " << why << "\n";
        exitCode = 2;
        return;
      }
      lab->engine->start();
      port = srv->port();
      std::cerr << "labseq repl: inventory from " << lab->inventorySource << "\n";
      std::cout << "labseq repl: " << lab->description << ", its own journal for this session (:help for help)\n";
    } else {
      auto colon = o->connect.rfind(':');
      if (colon == std::string::npos) {
        std::cerr << "labseq repl: --connect wants HOST:PORT\n";
        exitCode = 2;
        return;
      }
      host = o->connect.substr(0, colon);
      port = static_cast<uint16_t>(std::atoi(o->connect.c_str() + colon + 1));
      std::ifstream f(o->tokenFile);
      std::getline(f, token);
      if (token.empty()) {
        std::cerr << "labseq repl: give the server's --token-file\n";
        exitCode = 2;
        return;
      }
    }
    server::ClientTls tls;
    tls.enabled = o->tls;
    tls.caFile = o->caFile;
    if (!repl.client.connect(host, port, why, tls) || !repl.client.login(token, why, true, kLockTimeout)) {
      std::cerr << "labseq repl: " << why << "\n";
      exitCode = 2;
      return;
    }
    if (!o->connect.empty()) std::cout << "labseq repl: connected to " << o->connect << " (:help for help)\n";
    repl.loadNames();
    struct sigaction sa {};
    sa.sa_handler = onSigint;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, nullptr);
    rl_attempted_completion_function = complete;
    std::string history = o->history;
    if (history.empty()) {
      const char* home = std::getenv("HOME");
      history = std::string(home ? home : ".") + "/.labseq_history";
    }
    using_history();
    read_history(history.c_str());
    try {
      for (;;) {
        gInterrupted = false;
        char* raw = readline("labseq> ");
        if (!raw && gInterrupted.exchange(false)) {  // Ctrl-C at the prompt: a fresh line
          std::cout << "\n";
          continue;
        }
        if (!raw) {
          std::cout << "\n";
          break;
        }
        std::string line = raw;
        std::free(raw);
        std::size_t b = line.find_first_not_of(" \t"), e = line.find_last_not_of(" \t\r\n");
        if (b == std::string::npos) continue;
        line = line.substr(b, e - b + 1);
        add_history(line.c_str());
        if (const std::size_t bad = lang::firstUnprintable(line); bad != std::string::npos) {  // a terminal not set to UTF-8
          std::cout << "error: the line is not UTF-8 text: byte " << lang::printableLine(line.substr(bad, 1)) << " at column " << bad + 1
                    << " (set the terminal to UTF-8)\n";
          continue;
        }
        if (line[0] == ':') repl.colon(line);
        else repl.runLine(line);
        std::cout.flush();
      }
    } catch (int) {
    }
    write_history(history.c_str());
    repl.releaseLock();
    repl.client.close();
    if (srv) srv->stop();
    if (lab) lab->engine->stop();
    if (!scratch.empty()) std::filesystem::remove_all(scratch);
    exitCode = 0;
  });
}

}  // namespace labseq::cli
