#include "runtime/server/server.hpp"

#include <asio.hpp>
#include <asio/ssl.hpp>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <deque>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <sstream>
#include <thread>
#include <unistd.h>

#include "lang/statecheck.hpp"
#include "runtime/database.hpp"
#include "runtime/server/auth.hpp"
#include "runtime/server/engine.hpp"

namespace labseq::server {

namespace {
using tcp = asio::ip::tcp;
using Clock = std::chrono::steady_clock;
double seconds(Clock::duration d) { return std::chrono::duration<double>(d).count(); }

// Methods that need the control lock.
bool needsLock(const std::string& m) {
  static const char* list[] = {"invoke", "exec", "pause", "resume", "abort", "step", "estop.reset", "reload", "state.set"};
  for (const char* s : list)
    if (m == s) return true;
  return false;
}
}  // namespace

// ---- sessions ---------------------------------------------------------------------------------

class Session : public std::enable_shared_from_this<Session> {
 public:
  explicit Session(Server::Impl& server, uint64_t id) : server_(server), id_(id) {}
  virtual ~Session() = default;
  virtual void start() = 0;
  virtual void close() = 0;
  virtual std::string peer() const = 0;
  void send(std::string payload);
  void sendThenClose(std::string payload) {
    closeAfterWrite_ = true;
    send(std::move(payload));
  }
  uint64_t id() const { return id_; }
  bool authed = false;
  bool subscribed = false;
  bool closed = false;

 protected:
  void onBytes(const char* data, std::size_t n);
  virtual void writeNext() = 0;
  Server::Impl& server_;
  uint64_t id_;
  std::deque<std::string> out_;
  std::size_t queued_ = 0;
  bool writing_ = false, closeAfterWrite_ = false;
  std::unique_ptr<FrameReader> reader_;
};

struct Server::Impl {
  Impl(ServerOptions o, Engine& e, const vm::BuiltinTable& b) : options(std::move(o)), engine(e), builtins(b), acceptor(io), lockTimer(io), wake(io), ssl(asio::ssl::context::tls_server) {}

  ServerOptions options;
  Engine& engine;
  const vm::BuiltinTable& builtins;
  asio::io_context io;
  tcp::acceptor acceptor;
  asio::steady_timer lockTimer;
  asio::posix::stream_descriptor wake;
  uint64_t wakeBuf = 0;
  asio::ssl::context ssl;
  std::thread thread;
  std::thread worker;  // lint
  asio::io_context workIo;
  std::unique_ptr<asio::executor_work_guard<asio::io_context::executor_type>> workGuard;

  uint64_t nextSession = 1, nextTicket = 1;
  std::map<uint64_t, std::weak_ptr<Session>> sessions;
  struct Pending {
    uint64_t session;
    json id;
    std::string method;
  };
  std::map<uint64_t, Pending> pending;
  // What the network side knows, from the loop's events.
  json status = json{{"state", "idle"}, {"execution", nullptr}};
  std::map<int64_t, json> executions;
  std::map<int64_t, uint64_t> invoker;  // execution -> session
  int64_t active = 0;                   // running execution (0: none)
  bool invokePending = false;
  std::shared_ptr<const vm::Program> program;
  json functionsCache, describeCache;
  // The control lock.
  uint64_t lockHolder = 0;
  std::string lockId, lockPeer;
  double lockTimeoutS = 0;
  Clock::time_point lockExpiry{};

  void log(const std::string& s) {
    if (options.log) options.log(s);
    else std::cerr << "labseq serve: " << s << std::endl;
  }
  void accept();
  void armWake();
  void drainEvents();
  void armLockTimer();
  void dispatch(Session& s, Request& r);
  void forget(uint64_t session) { sessions.erase(session); }
  std::shared_ptr<Session> session(uint64_t id) {
    auto it = sessions.find(id);
    return it == sessions.end() ? nullptr : it->second.lock();
  }
  void notify(int64_t execution, const std::string& method, const json& params);
  void notifyAll(const std::string& method, const json& params);
  json lockJson(const Session& s) const;
  bool lockHeldBy(const Session& s) const { return lockHolder == s.id() && Clock::now() < lockExpiry; }
  const json& functions();
  const json& describe();
  void submit(Session& s, Request& r, Command&& c);
};

void Session::send(std::string payload) {
  if (closed) return;
  std::string f = frame(payload);
  queued_ += f.size();
  if (queued_ > server_.options.maxQueuedBytes) {
    server_.log("dropping " + peer() + ": it does not read its replies (" + std::to_string(queued_) + " bytes queued)");
    close();
    return;
  }
  out_.push_back(std::move(f));
  if (!writing_) writeNext();
}

void Session::onBytes(const char* data, std::size_t n) {
  if (!reader_) reader_ = std::make_unique<FrameReader>(server_.options.maxFrame);
  reader_->feed(data, n);
  std::string msg;
  for (;;) {
    if (closed || closeAfterWrite_) return;
    auto res = reader_->next(msg);
    if (res == FrameReader::Result::NeedMore) return;
    if (res == FrameReader::Result::TooLarge) {
      server_.log(peer() + ": frame of " + std::to_string(reader_->announced()) + " bytes is over the limit; closing");
      sendThenClose(makeError(nullptr, {code::kFrameTooLarge, "frame too large: " + std::to_string(reader_->announced()) + " bytes announced, the limit is " + std::to_string(server_.options.maxFrame), nullptr}));
      return;
    }
    if (res == FrameReader::Result::Empty) {
      sendThenClose(makeError(nullptr, {code::kInvalidRequest, "invalid request: empty frame", nullptr}));
      return;
    }
    Request req;
    RpcError err;
    json id;
    if (!parseRequest(msg, req, err, id)) {
      send(makeError(id, err));
      continue;
    }
    server_.dispatch(*this, req);
  }
}

template <class Stream>
class StreamSession final : public Session {
 public:
  StreamSession(Server::Impl& server, uint64_t id, Stream stream) : Session(server, id), stream_(std::move(stream)) {
    asio::error_code ec;
    auto ep = stream_.lowest_layer().remote_endpoint(ec);
    peer_ = ec ? std::string("?") : ep.address().to_string() + ":" + std::to_string(ep.port());
  }
  StreamSession(Server::Impl& server, uint64_t id, tcp::socket socket, asio::ssl::context& ctx)
      : Session(server, id), stream_(std::move(socket), ctx) {
    asio::error_code ec;
    auto ep = stream_.lowest_layer().remote_endpoint(ec);
    peer_ = ec ? std::string("?") : ep.address().to_string() + ":" + std::to_string(ep.port());
  }
  std::string peer() const override { return peer_; }

  void start() override {
    if constexpr (std::is_same_v<Stream, tcp::socket>) {
      read();
    } else {
      auto self = shared_from_this();
      stream_.async_handshake(asio::ssl::stream_base::server, [this, self](const asio::error_code& ec) {
        if (ec) {
          server_.log(peer_ + ": TLS handshake failed: " + ec.message());
          close();
          return;
        }
        read();
      });
    }
  }
  void close() override {
    if (closed) return;
    closed = true;
    asio::error_code ec;
    stream_.lowest_layer().shutdown(tcp::socket::shutdown_both, ec);
    stream_.lowest_layer().close(ec);
    server_.forget(id_);
  }

 private:
  void read() {
    auto self = shared_from_this();
    stream_.async_read_some(asio::buffer(buf_), [this, self](const asio::error_code& ec, std::size_t n) {
      if (ec) {
        close();
        return;
      }
      onBytes(buf_, n);
      if (!closed) read();
    });
  }
  void writeNext() override {
    if (out_.empty() || closed) {
      writing_ = false;
      if (closeAfterWrite_ && !closed) close();
      return;
    }
    writing_ = true;
    auto self = shared_from_this();
    asio::async_write(stream_, asio::buffer(out_.front()), [this, self](const asio::error_code& ec, std::size_t) {
      if (ec) {
        close();
        return;
      }
      queued_ -= out_.front().size();
      out_.pop_front();
      writeNext();
    });
  }

  Stream stream_;
  std::string peer_;
  char buf_[16384];
};

using PlainSession = StreamSession<tcp::socket>;
using TlsSession = StreamSession<asio::ssl::stream<tcp::socket>>;

// ---- accepting, events, the lock timer --------------------------------------------------------

void Server::Impl::accept() {
  acceptor.async_accept([this](const asio::error_code& ec, tcp::socket socket) {
    if (ec) {
      if (ec != asio::error::operation_aborted) accept();
      return;
    }
    if (sessions.size() >= options.maxClients) {
      log("refusing a connection: " + std::to_string(sessions.size()) + " clients already");
      asio::error_code ignore;
      socket.close(ignore);
    } else {
      socket.set_option(tcp::no_delay(true));
      uint64_t id = nextSession++;
      std::shared_ptr<Session> s;
      if (options.plain) s = std::make_shared<PlainSession>(*this, id, std::move(socket));
      else s = std::make_shared<TlsSession>(*this, id, std::move(socket), ssl);
      sessions[id] = s;
      s->start();
    }
    accept();
  });
}

void Server::Impl::armWake() {
  wake.async_read_some(asio::buffer(&wakeBuf, sizeof wakeBuf), [this](const asio::error_code& ec, std::size_t) {
    if (ec == asio::error::operation_aborted) return;
    drainEvents();
    armWake();
  });
}

void Server::Impl::notify(int64_t execution, const std::string& method, const json& params) {
  std::string msg;
  auto inv = invoker.find(execution);
  uint64_t invSession = inv == invoker.end() ? 0 : inv->second;
  for (auto& [id, weak] : sessions) {
    auto s = weak.lock();
    if (!s || !s->authed) continue;
    if (id != invSession && !s->subscribed) continue;
    if (msg.empty()) msg = makeNotification(method, params);
    s->send(msg);
  }
}

// Every authenticated client is told (the operator must hear of an obstacle whoever invoked).
// The targets are collected first: a send may close a session and change the map.
void Server::Impl::notifyAll(const std::string& method, const json& params) {
  const std::string msg = makeNotification(method, params);
  std::vector<std::shared_ptr<Session>> targets;
  for (auto& [id, weak] : sessions)
    if (auto s = weak.lock(); s && s->authed) targets.push_back(std::move(s));
  for (auto& s : targets) s->send(msg);
}

void Server::Impl::drainEvents() {
  Event e;
  while (engine.poll(e)) {
    switch (e.kind) {
      case EvKind::Reply: {
        auto it = pending.find(e.ticket);
        if (it == pending.end()) break;
        Pending p = std::move(it->second);
        pending.erase(it);
        if ((p.method == "invoke" || p.method == "exec")) {
          invokePending = false;
          if (e.ok && e.body.contains("execution")) invoker[e.body["execution"].get<int64_t>()] = p.session;
        }
        auto s = session(p.session);
        if (!s) break;
        s->send(e.ok ? makeResult(p.id, std::move(e.body)) : makeError(p.id, e.error));
        break;
      }
      case EvKind::Status:
        status = std::move(e.body);
        break;
      case EvKind::Progress: {
        int64_t id = e.body.value("execution", json(0)).is_number() ? e.body["execution"].get<int64_t>() : 0;
        if (e.body.contains("progress")) {
          if (executions.count(id)) executions[id]["progress"] = e.body["progress"];
          notify(id, "progress", e.body["progress"]);
        }
        break;
      }
      case EvKind::Execution: {
        int64_t id = e.body["execution"].get<int64_t>();
        if (e.ticket) {
          auto pit = pending.find(e.ticket);
          if (pit != pending.end() && pit->second.session) invoker[id] = pit->second.session;
        }
        json& x = executions[id];
        for (auto& [k, v] : e.body.items()) x[k] = v;
        std::string st = x.value("status", "");
        if (st == "running" || st == "paused") active = id;
        else if (active == id) active = 0;
        if (!e.body.value("recovered", false)) notify(id, "execution", x);
        while (executions.size() > 1000) executions.erase(executions.begin());
        break;
      }
      case EvKind::Notice:
        notifyAll("notice", e.body);
        break;
      case EvKind::Program:
        program = e.program;
        functionsCache = nullptr;
        describeCache = nullptr;
        break;
    }
  }
}

void Server::Impl::armLockTimer() {
  lockTimer.expires_after(std::chrono::milliseconds(250));
  lockTimer.async_wait([this](const asio::error_code& ec) {
    if (ec) return;
    if (lockHolder && Clock::now() >= lockExpiry) {
      log("the control lock of " + lockPeer + " lapsed after " + std::to_string(lockTimeoutS) + " s without a call");
      if (auto s = session(lockHolder)) s->send(makeNotification("lock.lapsed", {{"lock_id", lockId}}));
      lockHolder = 0;
      lockId.clear();
    }
    armLockTimer();
  });
}

// ---- methods ----------------------------------------------------------------------------------

const json& Server::Impl::functions() {
  if (!functionsCache.is_null()) return functionsCache;
  functionsCache = json::array();
  if (!program) return functionsCache;
  const vm::Program& p = *program;
  for (uint32_t i = 0; i < p.functions.size(); ++i) {
    const auto& f = p.functions[i];
    if (!f || f->name.rfind("__", 0) == 0) continue;
    json params = json::array();
    for (const auto& pi : f->params) params.push_back({{"name", pi.name}, {"kind", vm::argKindName(pi.kind)}});
    lang::Summary sum = lang::summarize(p, i);
    json req = json::array(), chg = json::array();
    for (auto [a, v] : sum.requires_) req.push_back({{"attribute", p.attributes[a].name}, {"value", p.attributes[a].values[v]}});
    for (auto [a, set] : sum.changes) {
      json values = json::array();
      for (std::size_t v = 0; v < p.attributes[a].values.size(); ++v)
        if (set & (1ull << v)) values.push_back(p.attributes[a].values[v]);
      if (set & lang::kUnknownBit) values.push_back("unknown");
      chg.push_back({{"attribute", p.attributes[a].name}, {"values", values}});
    }
    functionsCache.push_back({{"name", f->name}, {"file", f->file}, {"line", f->line}, {"params", params}, {"requires", req},
                              {"changes", chg}, {"declared", sum.declared}, {"summary", lang::formatSummary(p, sum)}});
  }
  return functionsCache;
}

const json& Server::Impl::describe() {
  if (!describeCache.is_null()) return describeCache;
  json commands = json::array();
  for (const auto& b : builtins.all()) commands.push_back({{"name", b.signature.name}, {"summary", b.signature.summary}});
  describeCache = {{"commands", commands}, {"devices", json::array()}, {"transforms", json::array()}, {"colors", json::array()},
                   {"functions", json::array()}, {"attributes", json::array()}};
  if (!program) return describeCache;
  for (const auto& d : program->devices) describeCache["devices"].push_back(d.name);
  for (const auto& t : program->globalTrsfNames) describeCache["transforms"].push_back(t);
  for (const auto& c : program->colors) describeCache["colors"].push_back(c.name);
  for (const auto& f : program->functions)
    if (f && f->name.rfind("__", 0) != 0) describeCache["functions"].push_back(f->name);
  for (const auto& a : program->attributes) describeCache["attributes"].push_back({{"name", a.name}, {"values", a.values}});
  return describeCache;
}

json Server::Impl::lockJson(const Session& s) const {
  bool held = lockHolder && Clock::now() < lockExpiry;
  json j = {{"held", held}, {"yours", held && lockHolder == s.id()}};
  if (held) {
    j["holder"] = lockPeer;
    j["expires_in_s"] = seconds(lockExpiry - Clock::now());
    j["timeout_s"] = lockTimeoutS;
  }
  return j;
}

void Server::Impl::submit(Session& s, Request& r, Command&& c) {
  uint64_t ticket = nextTicket++;
  c.ticket = ticket;
  c.who = s.peer();
  if (!engine.submit(std::move(c))) {
    if (!r.notification) s.send(makeError(r.id, {code::kOverloaded, "overloaded: the runtime loop's command queue is full; retry", nullptr}));
    if (r.method == "invoke" || r.method == "exec") invokePending = false;
    return;
  }
  if (!r.notification) pending[ticket] = {s.id(), r.id, r.method};
  else pending[ticket] = {0, nullptr, r.method};
}

void Server::Impl::dispatch(Session& s, Request& r) {
  const std::string& m = r.method;
  auto replyOk = [&](json result) {
    if (!r.notification) s.send(makeResult(r.id, std::move(result)));
  };
  auto replyErr = [&](int c, std::string msg, json data = nullptr) {
    if (!r.notification) s.send(makeError(r.id, {c, std::move(msg), std::move(data)}));
  };
  RpcError perr;
  if (m == "auth") {
    std::string token;
    if (!paramString(r.params, "token", token, perr)) return replyErr(perr.code, perr.message);
    if (!secretEquals(token, options.token)) {
      log(s.peer() + ": wrong token; closing");
      s.sendThenClose(makeError(r.id, {code::kUnauthenticated, "unauthenticated: wrong token", nullptr}));
      return;
    }
    s.authed = true;
    return replyOk({{"server", "labseq"}, {"protocol", 1}, {"tls", !options.plain}, {"session", s.id()}});
  }
  if (!s.authed) return replyErr(code::kUnauthenticated, "unauthenticated: call auth with the token first");

  // The holder's every call renews the lock.
  if (lockHeldBy(s)) lockExpiry = Clock::now() + std::chrono::milliseconds(static_cast<int64_t>(lockTimeoutS * 1000));
  if (needsLock(m) && !lockHeldBy(s)) {
    bool held = lockHolder && Clock::now() < lockExpiry;
    return replyErr(code::kLockRequired, held ? "the control lock is held by " + lockPeer + "; observe, or wait until it is released or lapses"
                                              : "this call needs the control lock: call lock.acquire first",
                    lockJson(s));
  }

  if (m == "ping") return replyOk({{"pong", true}});
  if (m == "status") {
    json st = status;
    st["lock"] = lockJson(s);
    if (invokePending && st.value("state", "") == "idle") st["state"] = "waiting";
    return replyOk(std::move(st));
  }
  if (m == "state") return replyOk({{"attributes", status.value("attributes", json::object())}});
  if (m == "functions.list") return replyOk({{"functions", functions()}});
  if (m == "describe") return replyOk(describe());
  if (m == "execution.get") {
    int64_t id = 0;
    if (!paramInt(r.params, "execution", id, perr)) return replyErr(perr.code, perr.message);
    auto it = executions.find(id);
    if (it == executions.end()) return replyErr(code::kNoSuchExecution, "no execution " + std::to_string(id) + " (ids come from invoke; the last 1000 are kept)");
    return replyOk(it->second);
  }
  if (m == "execution.list") {
    json out = json::array();
    for (auto& [id, x] : executions) out.push_back(x);
    return replyOk({{"executions", out}});
  }
  if (m == "subscribe") {
    bool on = true;
    if (!paramBool(r.params, "progress", on, perr, false)) return replyErr(perr.code, perr.message);
    s.subscribed = on;
    return replyOk({{"subscribed", on}});
  }
  if (m == "lock.acquire") {
    double timeout = options.lockTimeout;
    std::string reclaim;
    if (!paramNumber(r.params, "timeout", timeout, perr, false) || !paramString(r.params, "lock_id", reclaim, perr, false))
      return replyErr(perr.code, perr.message);
    if (!(timeout > 0) || timeout > options.lockMaxTimeout)
      return replyErr(code::kInvalidParams, "invalid params: 'timeout' must be in (0, " + std::to_string(options.lockMaxTimeout) + "] seconds");
    bool held = lockHolder && Clock::now() < lockExpiry;
    bool mine = held && (lockHolder == s.id() || (!reclaim.empty() && secretEquals(reclaim, lockId)));
    if (held && !mine) return replyErr(code::kLockRequired, "the control lock is held by " + lockPeer, lockJson(s));
    if (!mine) lockId = randomToken().substr(0, 32);
    lockHolder = s.id();
    lockPeer = s.peer();
    lockTimeoutS = timeout;
    lockExpiry = Clock::now() + std::chrono::milliseconds(static_cast<int64_t>(timeout * 1000));
    log("control lock granted to " + lockPeer + " (timeout " + std::to_string(timeout) + " s)");
    return replyOk({{"lock_id", lockId}, {"timeout_s", timeout}});
  }
  if (m == "lock.release") {
    if (!lockHeldBy(s)) return replyErr(code::kLockRequired, "you do not hold the control lock", lockJson(s));
    lockHolder = 0;
    lockId.clear();
    return replyOk({{"released", true}});
  }
  if (m == "lint") {
    std::string source, path;
    if (!paramString(r.params, "source", source, perr) || !paramString(r.params, "path", path, perr, false)) return replyErr(perr.code, perr.message);
    auto weak = s.weak_from_this();
    json id = r.id;
    bool note = r.notification;
    asio::post(workIo, [this, weak, id, note, source = std::move(source), path = std::move(path)] {
      json result = lintSource(options.roots, builtins, source, path);
      asio::post(io, [weak, id, note, result = std::move(result)]() mutable {
        if (auto sp = weak.lock(); sp && !note) sp->send(makeResult(id, std::move(result)));
      });
    });
    return;
  }
  if (m == "estop") {
    std::string reason;
    if (!paramString(r.params, "reason", reason, perr, false)) return replyErr(perr.code, perr.message);
    engine.requestEstop();  // taken by the loop before its next robot poll, even if the queue is full
    log("EMERGENCY STOP from " + s.peer() + (reason.empty() ? "" : ": " + reason));
    Command c;
    c.kind = CmdKind::EStop;
    c.text = reason;
    return submit(s, r, std::move(c));
  }
  if (m == "invoke" || m == "exec") {
    Command c;
    if (m == "invoke") {
      c.kind = CmdKind::Invoke;
      if (!paramString(r.params, "function", c.function, perr) || !paramStrings(r.params, "args", c.args, perr, false) ||
          !paramBool(r.params, "operator", c.flag, perr, false))
        return replyErr(perr.code, perr.message);
    } else {
      c.kind = CmdKind::Exec;
      if (!paramString(r.params, "source", c.function, perr) || !paramNumber(r.params, "speed", c.speed, perr, false))
        return replyErr(perr.code, perr.message);
      if (!(c.speed > 0 && c.speed <= 1)) return replyErr(code::kInvalidParams, "invalid params: 'speed' must be in (0, 1]");
    }
    if (status.value("estop", false)) return replyErr(code::kEmergencyStop, "the emergency stop is latched: reset it with estop.reset first");
    if (active || invokePending) {
      auto it = executions.find(active);
      std::string what = it != executions.end() ? "'" + it->second.value("function", "") + "' (execution " + std::to_string(active) + ")" : std::string("another invoke");
      return replyErr(code::kBusy, "busy: " + what + " is running; one function at a time (see docs/server.md, busy policy)", {{"execution", active}});
    }
    invokePending = true;
    return submit(s, r, std::move(c));
  }
  Command c;
  if (m == "pause") c.kind = CmdKind::Pause;
  else if (m == "resume") c.kind = CmdKind::Resume;
  else if (m == "abort") {
    c.kind = CmdKind::Abort;
    if (!paramString(r.params, "reason", c.text, perr, false)) return replyErr(perr.code, perr.message);
  } else if (m == "step") {
    c.kind = CmdKind::Step;
    c.flag = true;
    if (!paramBool(r.params, "on", c.flag, perr, false)) return replyErr(perr.code, perr.message);
  } else if (m == "estop.reset") {
    c.kind = CmdKind::EStopReset;
    log("emergency stop reset by " + s.peer());
  } else if (m == "reload") {
    c.kind = CmdKind::Reload;
  } else if (m == "state.set") {
    c.kind = CmdKind::StateSet;
    std::string reason;
    if (!paramString(r.params, "attribute", c.text, perr) || !paramString(r.params, "value", c.value, perr) ||
        !paramString(r.params, "reason", reason, perr))
      return replyErr(perr.code, perr.message);
    c.args.push_back(reason);
  } else if (m == "journal") {
    c.kind = CmdKind::Journal;
    c.limit = 50;
    if (!paramInt(r.params, "limit", c.limit, perr, false) || !paramString(r.params, "kind", c.text, perr, false))
      return replyErr(perr.code, perr.message);
    if (c.limit < 1 || c.limit > 10000) return replyErr(code::kInvalidParams, "invalid params: 'limit' must be in 1..10000");
  } else {
    return replyErr(code::kMethodNotFound, "method not found: '" + lang::printableLine(m.substr(0, 100)) + "'");
  }
  submit(s, r, std::move(c));
}

// ---- lint ------------------------------------------------------------------------------------

json lintSource(const std::vector<std::string>& roots, const vm::BuiltinTable& builtins, const std::string& source, const std::string& replaces) {
  namespace fs = std::filesystem;
  std::vector<std::string> files;
  std::error_code ec;
  fs::path replaced = replaces.empty() ? fs::path() : fs::weakly_canonical(replaces, ec);
  for (const auto& root : roots) {
    if (fs::is_directory(root, ec)) {
      for (auto it = fs::recursive_directory_iterator(root, fs::directory_options::skip_permission_denied, ec); it != fs::recursive_directory_iterator(); it.increment(ec)) {
        if (ec) break;
        const auto& p = it->path();
        if (p.filename().string().starts_with(".")) {
          if (it->is_directory()) it.disable_recursion_pending();
          continue;
        }
        if (it->is_regular_file() && p.extension() == ".seq") files.push_back(p.string());
      }
    } else {
      files.push_back(root);
    }
  }
  char dir[] = "/tmp/labseq-lint-XXXXXX";
  if (!::mkdtemp(dir)) return {{"ok", false}, {"errors", 1}, {"warnings", 0}, {"diagnostics", json::array()}, {"error", "cannot create a temporary directory"}};
  std::string tmp = std::string(dir) + "/" + (replaces.empty() ? std::string("input.seq") : fs::path(replaces).filename().string());
  std::ofstream(tmp, std::ios::binary) << source;
  std::vector<std::string> use;
  for (auto& f : files) {
    std::error_code e2;
    if (!replaced.empty() && fs::weakly_canonical(f, e2) == replaced) continue;
    use.push_back(f);
  }
  use.push_back(tmp);
  json out;
  {
    Database db(use, builtins);
    db.setAnalysis(lang::checkStateMachine);
    bool ok = db.refresh();
    std::ostringstream s;
    lang::printDiagnostics(s, db.sources(), db.diagnostics(), lang::DiagnosticFormat::Json);
    out = json::parse(s.str(), nullptr, false);
    if (out.is_discarded()) out = json::object();
    out["ok"] = ok;
    const std::string shown = replaces.empty() ? std::string("<input>") : replaces;
    auto fix = [&](json& d) {
      if (d.contains("file") && d["file"].is_string() && d["file"].get<std::string>() == tmp) d["file"] = shown;
    };
    if (out.contains("diagnostics"))
      for (auto& d : out["diagnostics"]) {
        fix(d);
        if (d.contains("notes"))
          for (auto& n : d["notes"]) fix(n);
      }
  }
  fs::remove_all(dir, ec);
  return out;
}

// ---- the server ------------------------------------------------------------------------------

Server::Server(ServerOptions options, Engine& engine, const vm::BuiltinTable& builtins)
    : impl_(std::make_unique<Impl>(std::move(options), engine, builtins)) {}
Server::~Server() { stop(); }

uint16_t Server::port() const {
  asio::error_code ec;
  auto ep = impl_->acceptor.local_endpoint(ec);
  return ec ? 0 : ep.port();
}

bool Server::start(std::string& why) {
  Impl& s = *impl_;
  if (s.options.token.size() < 16) {
    why = "no access token";
    return false;
  }
  if (!s.options.plain) {
    if (s.options.certFile.empty() || s.options.keyFile.empty()) {
      why = "TLS needs a certificate and a key (--tls-cert, --tls-key); plain TCP only with --plain";
      return false;
    }
    asio::error_code ec;
    s.ssl.set_options(asio::ssl::context::default_workarounds | asio::ssl::context::no_sslv2 | asio::ssl::context::no_sslv3 |
                      asio::ssl::context::no_tlsv1 | asio::ssl::context::no_tlsv1_1 | asio::ssl::context::single_dh_use, ec);
    s.ssl.use_certificate_chain_file(s.options.certFile, ec);
    if (ec) {
      why = "cannot read the TLS certificate '" + s.options.certFile + "': " + ec.message();
      return false;
    }
    s.ssl.use_private_key_file(s.options.keyFile, asio::ssl::context::pem, ec);
    if (ec) {
      why = "cannot read the TLS key '" + s.options.keyFile + "': " + ec.message();
      return false;
    }
  }
  asio::error_code ec;
  auto addr = asio::ip::make_address(s.options.address, ec);
  if (ec) {
    why = "bad address '" + s.options.address + "': " + ec.message();
    return false;
  }
  tcp::endpoint ep(addr, s.options.port);
  s.acceptor.open(ep.protocol(), ec);
  if (!ec) s.acceptor.set_option(tcp::acceptor::reuse_address(true), ec);
  if (!ec) s.acceptor.bind(ep, ec);
  if (!ec) s.acceptor.listen(asio::socket_base::max_listen_connections, ec);
  if (ec) {
    why = "cannot listen on " + s.options.address + ":" + std::to_string(s.options.port) + ": " + ec.message();
    return false;
  }
  if (s.options.plain) s.log("WARNING: plain TCP without TLS on " + s.options.address + ":" + std::to_string(port()) + " (--plain): the token and all traffic are readable on the network");
  if (!addr.is_loopback()) s.log("listening on a non-loopback address " + s.options.address);
  int fd = ::dup(s.engine.eventFd());
  s.wake.assign(fd);
  s.armWake();
  s.armLockTimer();
  s.accept();
  s.workGuard = std::make_unique<asio::executor_work_guard<asio::io_context::executor_type>>(s.workIo.get_executor());
  s.worker = std::thread([&s] { s.workIo.run(); });
  s.thread = std::thread([&s] {
    s.drainEvents();
    s.io.run();
  });
  return true;
}

void Server::stop() {
  Impl& s = *impl_;
  if (s.thread.joinable()) {
    asio::post(s.io, [&s] {
      asio::error_code ec;
      s.acceptor.close(ec);
      s.lockTimer.cancel();
      s.wake.cancel();
      for (auto& [id, w] : std::map<uint64_t, std::weak_ptr<Session>>(s.sessions))
        if (auto sp = w.lock()) sp->close();
      s.io.stop();
    });
    s.thread.join();
  }
  if (s.worker.joinable()) {
    s.workGuard.reset();
    s.workIo.stop();
    s.worker.join();
  }
}

}  // namespace labseq::server
