#pragma once
// The one control lock of the robot, for every transport (docs/server.md "The control lock",
// docs/sila.md): a client holding it over JSON-RPC excludes SiLA clients and vice versa. The
// transports decide which of their calls need it; this object only knows who holds it.
// Thread-safe (a mutex): the transports' threads call it, never the realtime loop.
#include <chrono>
#include <mutex>
#include <optional>
#include <string>
#include <string_view>

namespace labseq::control {

class ControlLock {
 public:
  using Clock = std::chrono::steady_clock;

  // An owner is a key its transport makes unique ("jsonrpc:12" for a JSON-RPC session, "sila" for
  // the SiLA transport, whose clients prove the lock with its identifier); the peer is for humans.
  struct Holder {
    std::string owner, peer, id;
    double timeoutS = 0;  // 0 = no timeout
  };
  struct Grant {
    bool granted = false;
    std::string id;    // the lock identifier (granted)
    std::string peer;  // who holds it (refused)
  };

  // Grants the lock to `owner` for `timeoutS` without a call (0 = no timeout) under identifier
  // `newId`, unless another holds it; the holder itself, or a caller presenting the current
  // identifier as `reclaim`, keeps (takes over) the lock and its identifier. `exclusive`: refused
  // whenever the lock is held (SiLA's LockServer, whose clients share one owner).
  Grant acquire(std::string_view owner, std::string_view peer, double timeoutS, std::string newId, std::string_view reclaim = {},
                bool exclusive = false);
  // Releases it if `owner` holds it (and, when given, `id` is its identifier). False otherwise.
  bool release(std::string_view owner, std::optional<std::string_view> id = std::nullopt);
  // Whether `owner` holds it (with identifier `id` when given); a yes renews the timeout.
  bool holdsAndRenew(std::string_view owner, std::optional<std::string_view> id = std::nullopt);
  // The holder now, if any (a lapsed lock is no longer held).
  std::optional<Holder> holder();
  // Seconds to the lapse of the held lock (0 when not held or without timeout).
  double remainingS();
  // The holder whose lock lapsed since the last call, if its owner starts with `prefix`: the
  // transport that owns it tells its client once.
  std::optional<Holder> takeLapsed(std::string_view prefix);

 private:
  void lapseIfDue(Clock::time_point now);  // with mu_ held
  std::mutex mu_;
  std::optional<Holder> holder_;
  Clock::time_point expiry_{};
  std::optional<Holder> lapsed_;
};

}  // namespace labseq::control
