#pragma once
// A tablet that remembers what it was asked to show.

#include <string>

#include "sdk/tablet.h"

namespace holonav::sim {

class SimTablet : public sdk::Tablet {
 public:
  explicit SimTablet(std::string robot_ip = "127.0.0.1") : robot_ip_(std::move(robot_ip)) {}
  bool showWebview(const std::string& url) override {
    url_ = url;
    return true;
  }
  bool hideWebview() override {
    url_.clear();
    return true;
  }
  std::string robotIp() override { return robot_ip_; }
  /// The URL shown now; empty when hidden.
  const std::string& ShownUrl() const { return url_; }

 private:
  std::string robot_ip_;
  std::string url_;
};

}  // namespace holonav::sim
