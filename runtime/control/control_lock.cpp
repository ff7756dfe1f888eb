#include "runtime/control/control_lock.hpp"

namespace labseq::control {

namespace {
// Constant-time comparison: the time depends only on the lengths.
bool sameSecret(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  unsigned char diff = 0;
  for (std::size_t i = 0; i < a.size(); ++i) diff |= static_cast<unsigned char>(a[i] ^ b[i]);
  return diff == 0;
}
ControlLock::Clock::time_point expiryAfter(ControlLock::Clock::time_point now, double timeoutS) {
  if (timeoutS <= 0) return ControlLock::Clock::time_point::max();
  return now + std::chrono::duration_cast<ControlLock::Clock::duration>(std::chrono::duration<double>(timeoutS));
}
}  // namespace

void ControlLock::lapseIfDue(Clock::time_point now) {
  if (holder_ && now >= expiry_) {
    lapsed_ = std::move(holder_);
    holder_.reset();
  }
}

ControlLock::Grant ControlLock::acquire(std::string_view owner, std::string_view peer, double timeoutS, std::string newId, std::string_view reclaim,
                                       bool exclusive) {
  std::lock_guard<std::mutex> g(mu_);
  const auto now = Clock::now();
  lapseIfDue(now);
  if (holder_) {
    const bool mine = !exclusive && (holder_->owner == owner || (!reclaim.empty() && sameSecret(reclaim, holder_->id)));
    if (!mine) return {false, {}, holder_->peer};
    newId = holder_->id;
  }
  holder_ = Holder{std::string(owner), std::string(peer), std::move(newId), timeoutS};
  expiry_ = expiryAfter(now, timeoutS);
  return {true, holder_->id, {}};
}

bool ControlLock::release(std::string_view owner, std::optional<std::string_view> id) {
  std::lock_guard<std::mutex> g(mu_);
  lapseIfDue(Clock::now());
  if (!holder_ || holder_->owner != owner || (id && !sameSecret(*id, holder_->id))) return false;
  holder_.reset();
  return true;
}

bool ControlLock::holdsAndRenew(std::string_view owner, std::optional<std::string_view> id) {
  std::lock_guard<std::mutex> g(mu_);
  const auto now = Clock::now();
  lapseIfDue(now);
  if (!holder_ || holder_->owner != owner || (id && !sameSecret(*id, holder_->id))) return false;
  expiry_ = expiryAfter(now, holder_->timeoutS);
  return true;
}

std::optional<ControlLock::Holder> ControlLock::holder() {
  std::lock_guard<std::mutex> g(mu_);
  lapseIfDue(Clock::now());
  return holder_;
}

double ControlLock::remainingS() {
  std::lock_guard<std::mutex> g(mu_);
  const auto now = Clock::now();
  lapseIfDue(now);
  if (!holder_ || expiry_ == Clock::time_point::max()) return 0;
  return std::chrono::duration<double>(expiry_ - now).count();
}

std::optional<ControlLock::Holder> ControlLock::takeLapsed(std::string_view prefix) {
  std::lock_guard<std::mutex> g(mu_);
  lapseIfDue(Clock::now());
  if (!lapsed_ || !lapsed_->owner.starts_with(prefix)) return std::nullopt;
  std::optional<Holder> out = std::move(lapsed_);
  lapsed_.reset();
  return out;
}

}  // namespace labseq::control
