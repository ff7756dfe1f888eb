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
#include <optional>
#include <sstream>
#include <sys/resource.h>
#include <thread>
#include <unistd.h>
#include <vector>
#if defined(__GLIBC__)
#include <malloc.h>
#endif

#include "lang/statecheck.hpp"
#include "runtime/control/engine.hpp"
#include "runtime/database.hpp"
#include "runtime/server/auth.hpp"
#include "runtime/server/log_limit.hpp"
#include "runtime/state/journal.hpp"

namespace labseq::server {

using control::CmdKind;
using control::Command;
using control::Engine;
using control::EvKind;
using control::Event;

namespace {
using tcp = asio::ip::tcp;
using Clock = std::chrono::steady_clock;

// Methods that need the control lock.
bool needsLock(const std::string& m) {
  static const char* list[] = {"invoke", "exec", "pause", "resume", "abort", "step", "estop.reset", "reload", "state.set"};
  for (const char* s : list)
    if (m == s) return true;
  return false;
}

// Text a client chose (reasons, values) as it may appear in the log: one line, no control
// characters or escape sequences (shown as \xNN), at most 200 bytes.
std::string logText(std::string_view text) {
  constexpr std::size_t kMax = 200;
  std::string out = lang::printableLine(text.substr(0, kMax));
  if (text.size() > kMax) out += "...";
  return out;
}

constexpr std::size_t kPreAuthRead = 1024;  // read buffer of a connection until it authenticates
constexpr std::size_t kAuthedRead = 16384;
constexpr std::size_t kPreAuthQueued = 16384;  // replies queued for a connection until it authenticates
constexpr int kMaxQueuedLints = 8;             // lint requests waiting for the worker, all clients
constexpr int kMaxQueuedJournals = 16;         // journal requests waiting for the worker, all clients
constexpr std::size_t kEstopOnlySlots = 4;     // token holders admitted past --max-clients
constexpr auto kHousekeeping = std::chrono::milliseconds(100);
constexpr auto kTrimQuiet = std::chrono::milliseconds(250);  // a burst of closes is over
// TLS 1.2: forward-secret (ECDHE) AEAD suites only; TLS 1.3's suites are all of that kind.
constexpr const char* kTls12Ciphers =
    "ECDHE-ECDSA-AES128-GCM-SHA256:ECDHE-RSA-AES128-GCM-SHA256:ECDHE-ECDSA-AES256-GCM-SHA384:ECDHE-RSA-AES256-GCM-SHA384:"
    "ECDHE-ECDSA-CHACHA20-POLY1305:ECDHE-RSA-CHACHA20-POLY1305";
constexpr const char* kTls13Suites = "TLS_AES_128_GCM_SHA256:TLS_AES_256_GCM_SHA384:TLS_CHACHA20_POLY1305_SHA256";
}  // namespace

// ---- sessions ---------------------------------------------------------------------------------

class Session : public std::enable_shared_from_this<Session> {
 public:
  explicit Session(Server::Impl& server, uint64_t id) : server_(server), id_(id), buf_(kPreAuthRead) {}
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
  // After a successful auth: the full frame limit and read buffer.
  void authenticate(std::size_t maxFrame) {
    authed = true;
    if (reader_) reader_->setLimit(maxFrame);
    buf_.resize(kAuthedRead);
  }
  // The deadline this connection missed at `now` (handshake, auth, a frame), or null.
  const char* expired(Clock::time_point now, const ServerOptions& o) const {
    auto over = [&](Clock::time_point since, double limit) { return now - since > std::chrono::duration<double>(limit); };
    if (handshaking && over(opened, o.handshakeTimeout)) return "TLS handshake not done in time";
    if ((!authed || estopOnly) && over(opened, o.authTimeout)) return authed ? "estop-only connection over its time" : "no successful auth in time";
    if (frameStarted != Clock::time_point::max() && over(frameStarted, o.frameTimeout)) return "a frame not complete in time";
    return nullptr;
  }
  bool authed = false;
  bool subscribed = false;
  bool closed = false;
  bool handshaking = false;
  bool estopOnly = false;  // admitted past --max-clients: estop, status, ping, until the auth deadline
  const Clock::time_point opened = Clock::now();

 protected:
  void onBytes(const char* data, std::size_t n);
  virtual void writeNext() = 0;
  Server::Impl& server_;
  uint64_t id_;
  std::deque<std::string> out_;
  std::size_t queued_ = 0;
  bool writing_ = false, closeAfterWrite_ = false;
  std::unique_ptr<FrameReader> reader_;
  std::vector<char> buf_;  // small until auth: an unauthenticated connection costs little
  Clock::time_point frameStarted = Clock::time_point::max();  // first byte of the frame being read
};

struct Server::Impl {
  Impl(ServerOptions o, Engine& e, const vm::BuiltinTable& b)
      : options(std::move(o)), engine(e), builtins(b), lock(e.controlLock()), acceptor(io), housekeepingTimer(io), acceptRetry(io), wake(io), ssl(asio::ssl::context::tls_server) {}

  ServerOptions options;
  Engine& engine;
  const vm::BuiltinTable& builtins;
  control::ControlLock& lock;  // the engine's: one for every transport
  asio::io_context io;
  tcp::acceptor acceptor;
  asio::steady_timer housekeepingTimer;  // the lock's lapse, deadlines, log summaries, trim
  asio::steady_timer acceptRetry;  // after a failed accept (out of descriptors)
  asio::posix::stream_descriptor wake;
  uint64_t wakeBuf = 0;
  asio::ssl::context ssl;
  std::thread thread;
  // Lint and the journal method: work that must not run on the network thread nor on the loop.
  std::thread worker;
  asio::io_context workIo;
  std::optional<state::Journal> journalReader;  // worker thread only: opened at the first journal request
  std::unique_ptr<asio::executor_work_guard<asio::io_context::executor_type>> workGuard;

  uint64_t nextSession = 1;
  int channel = -1;  // of the engine's events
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
  // The control lock's owners of this transport are its sessions.
  static std::string owner(const Session& s) { return "jsonrpc:" + std::to_string(s.id()); }
  // Log lines a remote peer can cause, each kind rate-limited (log_limit.hpp).
  struct Limited {
    const char* what;
    LogLimiter limit{5, std::chrono::seconds(10)};
  };
  Limited wrongToken{"wrong-token attempts"}, dropped{"dropped or refused connections"}, handshakeFailed{"failed TLS handshakes"};
  int lintsQueued = 0, journalsQueued = 0;
  std::size_t waitingAuth = 0;     // connections not closed that have not authenticated
  std::size_t maxWaitingAuth = 1;  // options.maxUnauthenticated, fitted to the descriptor limit at start
  std::size_t closedSinceTrim = 0;
  Clock::time_point lastClose{};

  void log(const std::string& s) {
    if (options.log) options.log(s);
    else std::cerr << "labseq serve: " << s << std::endl;
  }
  void logLimited(Limited& l, const std::string& peer, const std::string& line) {
    if (l.limit.allow(Clock::now(), peer)) log(line);
  }
  void accept();
  void makeRoomForUnauthenticated();
  std::size_t authenticatedCount() const;
  void admitEstopOnly(Session& s);
  void armWake();
  void drainEvents();
  void armHousekeeping();
  void housekeeping();
  void dispatch(Session& s, Request& r);
  void forget(uint64_t session, bool wasWaitingAuth) {
    sessions.erase(session);
    if (wasWaitingAuth) --waitingAuth;
    ++closedSinceTrim;
    lastClose = Clock::now();
  }
  std::shared_ptr<Session> session(uint64_t id) {
    auto it = sessions.find(id);
    return it == sessions.end() ? nullptr : it->second.lock();
  }
  void notify(int64_t execution, const std::string& method, const json& params);
  void notifyAll(const std::string& method, const json& params);
  json lockJson(const Session& s);
  const json& functions();
  const json& describe();
  Result<json> readJournal(const state::HistoryFilter& filter);
  void submit(Session& s, Request& r, Command&& c);
};

void Session::send(std::string payload) {
  if (closed) return;
  std::string f = frame(payload);
  queued_ += f.size();
  // Before auth only error replies are queued: a connection that sends requests without reading
  // the answers must not make the server hold megabytes for it.
  const bool full = authed && !estopOnly;
  const std::size_t limit = full ? server_.options.maxQueuedBytes : std::min(server_.options.maxQueuedBytes, kPreAuthQueued);
  if (queued_ > limit) {
    const std::string line = "dropping " + peer() + ": it does not read its replies (" + std::to_string(queued_) + " bytes queued)";
    if (full) server_.log(line);
    else server_.logLimited(server_.dropped, peer(), line);
    close();
    return;
  }
  out_.push_back(std::move(f));
  if (!writing_) writeNext();
}

void Session::onBytes(const char* data, std::size_t n) {
  if (!reader_) reader_ = std::make_unique<FrameReader>(authed ? server_.options.maxFrame : std::min(server_.options.maxFrame, server_.options.maxPreAuthFrame));
  if (reader_->buffered() == 0) frameStarted = Clock::now();
  reader_->feed(data, n);
  std::string msg;
  for (;;) {
    if (closed || closeAfterWrite_) return;
    auto res = reader_->next(msg);
    if (res == FrameReader::Result::NeedMore) {
      if (reader_->buffered() == 0) frameStarted = Clock::time_point::max();
      return;
    }
    if (res == FrameReader::Result::TooLarge) {
      const std::string limit = std::to_string(reader_->limit()) + (authed ? "" : " before auth");
      server_.logLimited(server_.dropped, peer(), peer() + ": frame of " + std::to_string(reader_->announced()) + " bytes is over the limit (" + limit + "); closing");
      sendThenClose(makeError(nullptr, {code::kFrameTooLarge, "frame too large: " + std::to_string(reader_->announced()) + " bytes announced, the limit is " + limit, nullptr}));
      return;
    }
    if (res == FrameReader::Result::Empty) {
      sendThenClose(makeError(nullptr, {code::kInvalidRequest, "invalid request: empty frame", nullptr}));
      return;
    }
    // The next frame, if its bytes are here already, began now.
    frameStarted = reader_->buffered() ? Clock::now() : Clock::time_point::max();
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
      handshaking = true;
      stream_.async_handshake(asio::ssl::stream_base::server, [this, self](const asio::error_code& ec) {
        handshaking = false;
        if (closed) return;  // dropped meanwhile (deadline, a newer connection, stop)
        if (ec) {
          server_.logLimited(server_.handshakeFailed, peer_, peer_ + ": TLS handshake failed: " + ec.message());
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
    server_.forget(id_, !authed);
  }

 private:
  void read() {
    auto self = shared_from_this();
    stream_.async_read_some(asio::buffer(buf_), [this, self](const asio::error_code& ec, std::size_t n) {
      if (ec) {
        close();
        return;
      }
      onBytes(buf_.data(), n);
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
};

using PlainSession = StreamSession<tcp::socket>;
using TlsSession = StreamSession<asio::ssl::stream<tcp::socket>>;

// ---- accepting, events, the lock timer --------------------------------------------------------

void Server::Impl::accept() {
  acceptor.async_accept([this](const asio::error_code& ec, tcp::socket socket) {
    if (ec == asio::error::operation_aborted) return;
    if (ec) {  // out of descriptors and the like: retry shortly instead of spinning
      logLimited(dropped, "", "cannot accept a connection: " + ec.message());
      acceptRetry.expires_after(std::chrono::milliseconds(100));
      acceptRetry.async_wait([this](const asio::error_code& e) {
        if (!e) accept();
      });
      return;
    }
    makeRoomForUnauthenticated();
    asio::error_code ignore;
    socket.set_option(tcp::no_delay(true), ignore);
    uint64_t id = nextSession++;
    std::shared_ptr<Session> s;
    if (options.plain) s = std::make_shared<PlainSession>(*this, id, std::move(socket));
    else s = std::make_shared<TlsSession>(*this, id, std::move(socket), ssl);
    sessions[id] = s;
    ++waitingAuth;
    s->start();
    accept();
  });
}

// A new connection always gets in: if the unauthenticated pool is full, its oldest member (the
// one that had the longest time to authenticate) is dropped. Authenticated slots are not touched.
void Server::Impl::makeRoomForUnauthenticated() {
  if (waitingAuth < maxWaitingAuth) return;
  for (auto& [id, weak] : sessions) {  // ids grow with time: the first one waiting is the oldest
    auto s = weak.lock();
    if (!s || s->authed || s->closed) continue;
    logLimited(dropped, s->peer(), "dropping " + s->peer() + ": not authenticated, and " + std::to_string(waitingAuth) +
                                       " connections are waiting for auth (the limit)");
    s->close();
    return;
  }
}

std::size_t Server::Impl::authenticatedCount() const {
  std::size_t n = 0;
  for (auto& [id, weak] : sessions)
    if (auto s = weak.lock(); s && s->authed && !s->estopOnly && !s->closed) ++n;
  return n;
}

// A token holder always gets the emergency stop through: past --max-clients it is admitted to a
// small pool of its own (the oldest there makes room) for estop, status and ping only.
void Server::Impl::admitEstopOnly(Session& s) {
  std::size_t n = 0;
  std::shared_ptr<Session> oldest;
  for (auto& [id, weak] : sessions) {
    auto o = weak.lock();
    if (!o || !o->estopOnly || o->closed) continue;
    if (!oldest) oldest = o;
    ++n;
  }
  if (n >= kEstopOnlySlots && oldest) oldest->close();
  s.estopOnly = true;
  s.authenticate(options.maxPreAuthFrame);
}

void Server::Impl::armWake() {
  wake.async_read_some(asio::buffer(&wakeBuf, sizeof wakeBuf), [this](const asio::error_code& ec, std::size_t) {
    if (ec == asio::error::operation_aborted) return;
    drainEvents();
    armWake();
  });
}

void Server::Impl::notify(int64_t execution, const std::string& method, const json& params) {
  auto inv = invoker.find(execution);
  uint64_t invSession = inv == invoker.end() ? 0 : inv->second;
  // The recipients first: a send may close its session, which erases it from `sessions`.
  std::vector<std::shared_ptr<Session>> to;
  for (auto& [id, weak] : sessions) {
    auto s = weak.lock();
    if (!s || !s->authed) continue;
    if (id != invSession && !s->subscribed) continue;
    to.push_back(std::move(s));
  }
  if (to.empty()) return;
  const std::string msg = makeNotification(method, params);
  for (auto& s : to) s->send(msg);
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
  while (engine.poll(channel, e)) {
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
          if (auto x = executions.find(id); x != executions.end()) {
            // execution.get while it runs: the record's step and elapsed time follow its progress.
            const json& p = e.body["progress"];
            x->second["progress"] = p;
            x->second["step"] = p.value("step", 0);
            x->second["elapsed_s"] = p.value("elapsed_s", 0.0);
          }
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

void Server::Impl::armHousekeeping() {
  housekeepingTimer.expires_after(kHousekeeping);
  housekeepingTimer.async_wait([this](const asio::error_code& ec) {
    if (ec) return;
    housekeeping();
    armHousekeeping();
  });
}

void Server::Impl::housekeeping() {
  const auto now = Clock::now();
  if (auto lapsed = lock.takeLapsed("jsonrpc:")) {
    log("the control lock of " + lapsed->peer + " lapsed after " + std::to_string(lapsed->timeoutS) + " s without a call");
    if (auto s = session(std::stoull(lapsed->owner.substr(8)))) s->send(makeNotification("lock.lapsed", {{"lock_id", lapsed->id}}));
  }
  std::vector<std::pair<std::shared_ptr<Session>, const char*>> late;
  for (auto& [id, weak] : sessions)
    if (auto s = weak.lock(); s && !s->closed)
      if (const char* why = s->expired(now, options)) late.emplace_back(std::move(s), why);
  for (auto& [s, why] : late) {
    logLimited(dropped, s->peer(), "dropping " + s->peer() + ": " + why);
    s->close();
  }
  for (Limited* l : {&wrongToken, &dropped, &handshakeFailed}) {
    std::string latest;
    if (std::size_t n = l->limit.takeSuppressed(now, latest))
      log(std::to_string(n) + " more " + l->what + " not logged in the last 10 s" + (latest.empty() ? "" : " (the latest from " + latest + ")"));
  }
  // After a burst of closed connections, give the freed memory back to the system.
  if (closedSinceTrim && now - lastClose > kTrimQuiet) {
    closedSinceTrim = 0;
#if defined(__GLIBC__)
    ::malloc_trim(0);
#endif
  }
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

json Server::Impl::lockJson(const Session& s) {
  auto h = lock.holder();
  json j = {{"held", h.has_value()}, {"yours", h && h->owner == owner(s)}};
  if (h) {
    j["holder"] = h->peer;
    j["expires_in_s"] = lock.remainingS();
    j["timeout_s"] = h->timeoutS;
  }
  return j;
}

void Server::Impl::submit(Session& s, Request& r, Command&& c) {
  uint64_t ticket = engine.newTicket();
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
      logLimited(wrongToken, s.peer(), s.peer() + ": wrong token; closing");
      s.sendThenClose(makeError(r.id, {code::kUnauthenticated, "unauthenticated: wrong token", nullptr}));
      return;
    }
    if (s.authed) return replyOk({{"server", "labseq"}, {"protocol", 1}, {"tls", !options.plain}, {"session", s.id()}, {"estop_only", s.estopOnly}});
    if (authenticatedCount() >= options.maxClients) {
      logLimited(dropped, s.peer(), s.peer() + ": " + std::to_string(options.maxClients) + " authenticated clients already (the limit); admitted for estop only");
      admitEstopOnly(s);
    } else {
      s.authenticate(options.maxFrame);
    }
    --waitingAuth;
    return replyOk({{"server", "labseq"}, {"protocol", 1}, {"tls", !options.plain}, {"session", s.id()}, {"estop_only", s.estopOnly}});
  }
  if (!s.authed) return replyErr(code::kUnauthenticated, "unauthenticated: call auth with the token first");
  if (s.estopOnly && m != "estop" && m != "status" && m != "ping")
    return replyErr(code::kOverloaded, "overloaded: " + std::to_string(options.maxClients) +
                                           " authenticated clients already (--max-clients); this connection may send estop, status and ping only");

  // The holder's every call renews the lock.
  const bool holds = lock.holdsAndRenew(owner(s));
  if (needsLock(m) && !holds) {
    auto h = lock.holder();
    return replyErr(code::kLockRequired, h ? "the control lock is held by " + h->peer + "; observe, or wait until it is released or lapses"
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
    auto grant = lock.acquire(owner(s), s.peer(), timeout, randomToken().substr(0, 32), reclaim);
    if (!grant.granted) return replyErr(code::kLockRequired, "the control lock is held by " + grant.peer, lockJson(s));
    log("control lock granted to " + s.peer() + " (timeout " + std::to_string(timeout) + " s)");
    return replyOk({{"lock_id", grant.id}, {"timeout_s", timeout}});
  }
  if (m == "lock.release") {
    if (!lock.release(owner(s))) return replyErr(code::kLockRequired, "you do not hold the control lock", lockJson(s));
    return replyOk({{"released", true}});
  }
  if (m == "lint") {
    std::string source, path, why;
    if (!paramString(r.params, "source", source, perr) || !paramString(r.params, "path", path, perr, false)) return replyErr(perr.code, perr.message);
    if (!path.empty() && !insideRoots(options.roots, path, why)) return replyErr(code::kInvalidParams, "invalid params: 'path': " + why);
    if (lintsQueued >= kMaxQueuedLints)
      return replyErr(code::kOverloaded, "overloaded: " + std::to_string(kMaxQueuedLints) + " lint requests are waiting already; retry");
    ++lintsQueued;
    auto weak = s.weak_from_this();
    json id = r.id;
    bool note = r.notification;
    asio::post(workIo, [this, weak, id, note, source = std::move(source), path = std::move(path)] {
      json result = lintSource(options.roots, builtins, source, path);
      asio::post(io, [this, weak, id, note, result = std::move(result)]() mutable {
        --lintsQueued;
        if (auto sp = weak.lock(); sp && !note) sp->send(makeResult(id, std::move(result)));
      });
    });
    return;
  }
  if (m == "journal") {  // read on the worker, from a read-only journal of its own: the loop never sees it
    int64_t limit = 50;
    std::string kind;
    if (!paramInt(r.params, "limit", limit, perr, false) || !paramString(r.params, "kind", kind, perr, false)) return replyErr(perr.code, perr.message);
    if (limit < 1 || limit > 10000) return replyErr(code::kInvalidParams, "invalid params: 'limit' must be in 1..10000");
    state::HistoryFilter filter;
    filter.limit = limit;
    if (!kind.empty()) {
      filter.kind = state::parseKind(kind);
      if (!filter.kind) return replyErr(code::kInvalidParams, "invalid params: unknown journal record kind '" + lang::printableLine(kind.substr(0, 100)) + "'");
    }
    if (journalsQueued >= kMaxQueuedJournals)
      return replyErr(code::kOverloaded, "overloaded: " + std::to_string(kMaxQueuedJournals) + " journal requests are waiting already; retry");
    ++journalsQueued;
    asio::post(workIo, [this, weak = s.weak_from_this(), id = r.id, note = r.notification, filter] {
      auto result = readJournal(filter);  // the reply is serialized here too: it can be large
      std::string frame = result ? makeResult(id, {{"records", std::move(*result)}})
                                 : makeError(id, {code::kInternal, "the journal cannot be read: " + result.error().message, nullptr});
      asio::post(io, [this, weak, note, frame = std::move(frame)]() mutable {
        --journalsQueued;
        if (auto sp = weak.lock(); sp && !note) sp->send(std::move(frame));
      });
    });
    return;
  }
  if (m == "estop") {
    std::string reason;
    if (!paramString(r.params, "reason", reason, perr, false)) return replyErr(perr.code, perr.message);
    engine.requestEstop();  // taken by the loop before its next robot poll, even if the queue is full
    log("EMERGENCY STOP from " + s.peer() + (reason.empty() ? "" : ": " + logText(reason)));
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
    log("state.set " + logText(c.text) + "=" + logText(c.value) + " asked by " + s.peer() + ": " + logText(reason));
    c.args.push_back(reason);
  } else {
    return replyErr(code::kMethodNotFound, "method not found: '" + lang::printableLine(m.substr(0, 100)) + "'");
  }
  submit(s, r, std::move(c));
}

// ---- journal (worker thread) ------------------------------------------------------------------

Result<json> Server::Impl::readJournal(const state::HistoryFilter& filter) {
  if (!journalReader) {
    auto j = state::Journal::open(engine.journalPath(), engine.journalSchema(), state::Access::ReadOnly);
    if (!j) return j.error();
    journalReader.emplace(std::move(*j));
  }
  auto rows = journalReader->history(filter);
  if (!rows) {
    journalReader.reset();  // reopened by the next request
    return rows.error();
  }
  return journalJson(*rows);
}

json journalJson(const std::vector<state::Record>& rows) {
  json out = json::array();
  for (const auto& r : rows) {
    json j = {{"seq", r.seq}, {"time_ns", r.timeNs}, {"kind", std::string(state::to_string(r.kind))}, {"text", state::formatRecord(r)}};
    if (!r.function.empty()) j["function"] = r.function;
    if (r.outcome) j["outcome"] = std::string(state::to_string(*r.outcome));
    if (r.invocation) j["invocation"] = r.invocation;
    if (!r.attribute.empty()) j["attribute"] = r.attribute;
    if (!r.key.empty()) j["key"] = r.key, j["value"] = json::parse(r.value, nullptr, false);
    if (!r.message.empty()) j["message"] = r.message;
    if (!r.who.empty()) j["who"] = r.who;
    out.push_back(std::move(j));
  }
  return out;
}

// ---- lint ------------------------------------------------------------------------------------

bool insideRoots(const std::vector<std::string>& roots, const std::string& path, std::string& why) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::path p = fs::weakly_canonical(fs::absolute(path, ec), ec);
  if (ec || p.extension() != ".seq" || p.filename().string().starts_with(".")) {
    why = "'" + logText(path) + "' is not the name of a .seq file";
    return false;
  }
  std::string list;
  for (const auto& root : roots) {
    std::error_code e2;
    const fs::path r = fs::weakly_canonical(fs::absolute(root, e2), e2);
    list += (list.empty() ? "" : ", ") + root;
    if (e2) continue;
    if (p == r) return true;
    if (!fs::is_directory(r, e2)) continue;
    const fs::path rel = p.lexically_relative(r);
    if (!rel.empty() && *rel.begin() != ".." && *rel.begin() != ".") return true;
  }
  why = "'" + logText(path) + "' is outside the script database (roots: " + logText(list) + ")";
  return false;
}

json lintSource(const std::vector<std::string>& roots, const vm::BuiltinTable& builtins, const std::string& source, const std::string& replaces) {
  namespace fs = std::filesystem;
  std::vector<std::string> files;
  std::error_code ec;
  if (std::string why; !replaces.empty() && !insideRoots(roots, replaces, why))
    return {{"ok", false}, {"errors", 1}, {"warnings", 0}, {"diagnostics", json::array()}, {"error", why}};
  fs::path replaced = replaces.empty() ? fs::path() : fs::weakly_canonical(replaces, ec);
  for (const auto& root : roots) {
    if (fs::is_directory(root, ec)) {
      for (auto it = fs::recursive_directory_iterator(root, fs::directory_options::skip_permission_denied, ec); it != fs::recursive_directory_iterator(); it.increment(ec)) {
        if (ec) break;
        const auto& p = it->path();
        // a link that loops or leads where the server may not look is skipped, as the database does
        std::error_code kind;
        if (p.filename().string().starts_with(".")) {
          if (it->is_directory(kind)) it.disable_recursion_pending();
          continue;
        }
        if (it->is_regular_file(kind) && p.extension() == ".seq") files.push_back(p.string());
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
    SSL_CTX* ctx = s.ssl.native_handle();
    SSL_CTX_set_options(ctx, SSL_OP_NO_RENEGOTIATION | SSL_OP_NO_COMPRESSION);
    SSL_CTX_set_mode(ctx, SSL_MODE_RELEASE_BUFFERS);  // OpenSSL frees its record buffers between records
    if (SSL_CTX_set_min_proto_version(ctx, TLS1_2_VERSION) != 1 || SSL_CTX_set_cipher_list(ctx, kTls12Ciphers) != 1 ||
        SSL_CTX_set_ciphersuites(ctx, kTls13Suites) != 1 || SSL_CTX_set1_groups_list(ctx, "X25519:P-256:P-384") != 1) {
      why = "the TLS library does not accept the cipher policy (TLS 1.3, TLS 1.2 with ECDHE AEAD suites)";
      return false;
    }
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
  s.maxWaitingAuth = std::max<std::size_t>(1, s.options.maxUnauthenticated);
  if (rlimit nofile{}; ::getrlimit(RLIMIT_NOFILE, &nofile) == 0 && nofile.rlim_cur != RLIM_INFINITY) {
    // Every connection is a descriptor: keep room for the authenticated ones, the estop-only
    // ones and the rest of the process (journal, robot, ...), so that accept never fails on them.
    const std::size_t reserved = s.options.maxClients + kEstopOnlySlots + 64;
    const std::size_t fit = nofile.rlim_cur > reserved + 8 ? static_cast<std::size_t>(nofile.rlim_cur) - reserved : 8;
    if (fit < s.maxWaitingAuth) {
      s.log("at most " + std::to_string(fit) + " connections may wait for auth at a time (the descriptor limit is " +
            std::to_string(nofile.rlim_cur) + "; ulimit -n raises it)");
      s.maxWaitingAuth = fit;
    }
  }
  if (s.options.plain) s.log("WARNING: plain TCP without TLS on " + s.options.address + ":" + std::to_string(port()) + " (--plain): the token and all traffic are readable on the network");
  if (!addr.is_loopback()) s.log("listening on a non-loopback address " + s.options.address);
  s.channel = s.engine.openChannel();
  if (s.channel < 0) {
    why = "the runtime loop has no event channel left for another transport";
    return false;
  }
  int fd = ::dup(s.engine.eventFd(s.channel));
  s.wake.assign(fd);
  s.armWake();
  s.armHousekeeping();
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
      s.housekeepingTimer.cancel();
      s.acceptRetry.cancel();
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
