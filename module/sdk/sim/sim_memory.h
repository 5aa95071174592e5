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
  /// All the values under one lock: a frame written by InsertDataList is read whole.
  sdk::MemoryValue getListData(const std::vector<std::string>& keys) override;
  /// Stores several values under one lock (a sensor's frame, as the robot's DCM writes it).
  void InsertDataList(const std::vector<std::string>& keys, const std::vector<double>& values);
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
