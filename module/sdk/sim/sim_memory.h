#pragma once
// In-process ALMemory: a map of values and synchronous event callbacks (called on the thread
// that raises the event, as qi does for a direct call).

#include <map>
#include <memory>
#include <mutex>
#include <vector>

#include "sdk/memory.h"

namespace holonav::sim {

class SimMemory : public sdk::Memory {
 public:
  void insertData(const std::string& key, const sdk::MemoryValue& value) override;
  sdk::MemoryValue getData(const std::string& key) override;
  void raiseEvent(const std::string& name, const sdk::MemoryValue& value) override;
  std::unique_ptr<sdk::Subscriber> subscriber(
      const std::string& event, std::function<void(const sdk::MemoryValue&)> callback) override;

  /// Every event raised so far, in order (for tests and the demo log).
  std::vector<std::pair<std::string, sdk::MemoryValue>> RaisedEvents() const;

 private:
  struct Subscription;
  mutable std::mutex mutex_;
  std::map<std::string, sdk::MemoryValue> data_;
  std::map<std::string, std::vector<std::weak_ptr<Subscription>>> subscribers_;
  std::vector<std::pair<std::string, sdk::MemoryValue>> raised_;
};

}  // namespace holonav::sim
