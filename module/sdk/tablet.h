#pragma once
// Pepper's tablet, mirroring NAOqi's ALTabletService.

#include <string>

namespace holonav::sdk {

class Tablet {
 public:
  virtual ~Tablet() = default;
  virtual bool showWebview(const std::string& url) = 0;
  virtual bool hideWebview() = 0;
  /// The robot's address as the tablet sees it (for URLs it shows).
  virtual std::string robotIp() = 0;
};

}  // namespace holonav::sdk
