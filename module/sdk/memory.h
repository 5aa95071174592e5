#pragma once
// The robot's key-value store and event bus, mirroring NAOqi's ALMemory.
// Values are JSON here (qi::AnyValue on the robot; the adapter converts).

#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace holonav::sdk {

using MemoryValue = nlohmann::json;

/// A subscription to one event; callbacks stop when it is destroyed (qi's signal link).
class Subscriber {
 public:
  virtual ~Subscriber() = default;
};

class Memory {
 public:
  virtual ~Memory() = default;
  virtual void insertData(const std::string& key, const MemoryValue& value) = 0;
  /// Throws std::out_of_range for an unknown key (ALMemory throws too).
  virtual MemoryValue getData(const std::string& key) = 0;
  /// The values of several keys in one call (ALMemory.getListData: one round trip for the 90
  /// laser values, as naoqi_driver reads them); a JSON array in the keys' order. Throws as
  /// getData for an unknown key. The default calls getData per key.
  virtual MemoryValue getListData(const std::vector<std::string>& keys) {
    MemoryValue values = MemoryValue::array();
    for (const std::string& key : keys) values.push_back(getData(key));
    return values;
  }
  /// Stores the value under `name` and calls every subscriber of `name`.
  virtual void raiseEvent(const std::string& name, const MemoryValue& value) = 0;
  virtual std::unique_ptr<Subscriber> subscriber(
      const std::string& event, std::function<void(const MemoryValue&)> callback) = 0;
};

}  // namespace holonav::sdk
