#pragma once
// Limits failed attempts (a wrong token, key or code) per client address: at most
// `max_per_window` failures in any `window_s`; beyond that every attempt from that address is
// refused unchecked until old failures leave the window. Memory is bounded: at most
// `max_addresses` addresses are remembered (those with the oldest last failure are forgotten
// first), so a flood of addresses cannot grow it. Times are seconds on one monotonic clock.

#include <cstddef>
#include <deque>
#include <map>
#include <string>

namespace holonav::common {

class FailureLimiter {
 public:
  explicit FailureLimiter(int max_per_window = 5, double window_s = 60.0,
                          std::size_t max_addresses = 4096)
      : max_per_window_(max_per_window), window_s_(window_s), max_addresses_(max_addresses) {}

  /// True when `address` may not try now.
  bool Limited(const std::string& address, double now) {
    const auto it = failures_.find(address);
    if (it == failures_.end()) return false;
    Expire(it->second, now);
    return static_cast<int>(it->second.size()) >= max_per_window_;
  }
  /// Records a failure of `address` at `now`.
  void Failed(const std::string& address, double now) {
    if (failures_.size() >= max_addresses_ && !failures_.count(address)) Prune(now);
    failures_[address].push_back(now);
  }
  std::size_t Addresses() const { return failures_.size(); }

 private:
  void Expire(std::deque<double>& list, double now) const {
    while (!list.empty() && list.front() <= now - window_s_) list.pop_front();
  }
  /// Drops expired entries; if none expired, the address whose last failure is oldest.
  void Prune(double now) {
    auto oldest = failures_.end();
    for (auto it = failures_.begin(); it != failures_.end();) {
      Expire(it->second, now);
      if (it->second.empty()) {
        it = failures_.erase(it);
        continue;
      }
      if (oldest == failures_.end() || it->second.back() < oldest->second.back()) oldest = it;
      ++it;
    }
    if (failures_.size() >= max_addresses_ && oldest != failures_.end()) failures_.erase(oldest);
  }

  int max_per_window_;
  double window_s_;
  std::size_t max_addresses_;
  std::map<std::string, std::deque<double>> failures_;
};

}  // namespace holonav::common
