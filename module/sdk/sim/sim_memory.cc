#include "sdk/sim/sim_memory.h"

#include <stdexcept>

namespace holonav::sim {

struct SimMemory::Subscription {
  std::function<void(const sdk::MemoryValue&)> callback;
};

namespace {
class SubscriberHandle : public sdk::Subscriber {
 public:
  explicit SubscriberHandle(std::shared_ptr<void> subscription)
      : subscription_(std::move(subscription)) {}

 private:
  std::shared_ptr<void> subscription_;  // the memory holds a weak_ptr to it
};
}  // namespace

void SimMemory::insertData(const std::string& key, const sdk::MemoryValue& value) {
  std::lock_guard<std::mutex> lock(mutex_);
  data_[key] = value;
}

sdk::MemoryValue SimMemory::getData(const std::string& key) {
  std::lock_guard<std::mutex> lock(mutex_);
  const auto it = data_.find(key);
  if (it == data_.end()) throw std::out_of_range("ALMemory: no data for key " + key);
  return it->second;
}

sdk::MemoryValue SimMemory::getListData(const std::vector<std::string>& keys) {
  std::lock_guard<std::mutex> lock(mutex_);
  sdk::MemoryValue values = sdk::MemoryValue::array();
  for (const std::string& key : keys) {
    const auto it = data_.find(key);
    if (it == data_.end()) throw std::out_of_range("ALMemory: no data for key " + key);
    values.push_back(it->second);
  }
  return values;
}

void SimMemory::InsertDataList(const std::vector<std::string>& keys,
                               const std::vector<double>& values) {
  std::lock_guard<std::mutex> lock(mutex_);
  for (std::size_t i = 0; i < keys.size() && i < values.size(); ++i) data_[keys[i]] = values[i];
}

void SimMemory::raiseEvent(const std::string& name, const sdk::MemoryValue& value) {
  std::vector<std::shared_ptr<Subscription>> to_call;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    data_[name] = value;
    raised_.emplace_back(name, value);
    auto& list = subscribers_[name];
    for (auto it = list.begin(); it != list.end();) {
      if (auto s = it->lock()) {
        to_call.push_back(s);
        ++it;
      } else {
        it = list.erase(it);
      }
    }
  }
  for (const auto& s : to_call) s->callback(value);  // outside the lock: callbacks may call us
}

std::unique_ptr<sdk::Subscriber> SimMemory::subscriber(
    const std::string& event, std::function<void(const sdk::MemoryValue&)> callback) {
  auto subscription = std::make_shared<Subscription>(Subscription{std::move(callback)});
  std::lock_guard<std::mutex> lock(mutex_);
  subscribers_[event].push_back(subscription);
  return std::make_unique<SubscriberHandle>(subscription);
}

std::vector<std::pair<std::string, sdk::MemoryValue>> SimMemory::RaisedEvents() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return raised_;
}

}  // namespace holonav::sim
