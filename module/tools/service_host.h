#pragma once
// The service's network side, the same on the robot and on a PC: the rosbridge websocket
// server for the companion app (with pairing; the service's outputs on /holonav/status,
// /holonav/foot_pose, /holonav/path, /holonav/device_pose) and the web page's HTTP server,
// behind the operator key (http/operator_access.h). Both run on one thread of their own; the
// service's robot loop stays on the caller's. Once they listen, the robot's tablet (when one is
// given) opens the page with the key in its fragment, so it logs in without typing.

#include <atomic>
#include <boost/asio/io_context.hpp>
#include <functional>
#include <memory>
#include <mutex>
#include <thread>
#include <vector>

#include "common/result.h"
#include "http/operator_access.h"
#include "protocol/pairing.h"
#include "sdk/tablet.h"
#include "server/server.h"
#include "service/holonav_service.h"
#include "service/service_config.h"

namespace holonav::http {
class Api;
class HttpServer;
}  // namespace holonav::http

namespace holonav::tools {

class ServiceHost {
 public:
  /// Binds the servers (ports 0: free ones) and starts their thread. `robot_now` is the robot
  /// clock (device poses are stamped with it on receipt); it must be safe to call from the
  /// servers' thread. Errors name what failed (a port in use, a bad TLS file, the token file).
  /// With a `tablet`, it shows PageUrl(tablet_host) (config.service.web_url's address instead,
  /// when set); 198.18.0.1 is the head's address on Pepper's internal tablet link.
  static Result<std::unique_ptr<ServiceHost>> Start(service::HoloNavService& service,
                                                    const service::HoloNavConfig& config,
                                                    std::function<double()> robot_now,
                                                    sdk::Tablet* tablet = nullptr,
                                                    const std::string& tablet_host = "198.18.0.1");
  ~ServiceHost();

  unsigned short BridgePort() const { return bridge_port_; }
  unsigned short HttpPort() const { return http_port_; }
  std::string Token() const { return token_; }
  /// The operator key (docs/api.md: the security model).
  std::string OperatorKey() const { return access_->Key(); }
  /// The page at http://host:HttpPort()/ with the key in its fragment (#key=...): the page logs
  /// in with it and removes it from the address bar. A fragment is never sent to a server.
  std::string PageUrl(const std::string& host) const;
  /// Opens the page on the tablet: PageUrl(tablet_host), or config.service.web_url's address
  /// with the key. Start does it once; call it again when the tablet restarts (NAOqi came
  /// back). False (and a line on stderr) when the tablet did not open it.
  bool ShowOnTablet(sdk::Tablet& tablet, const std::string& tablet_host);
  /// Stops the servers and joins their thread.
  void Shutdown();

 private:
  ServiceHost() = default;

  std::unique_ptr<bridge::Pairing> pairing_;
  std::string token_;
  boost::asio::io_context io_;
  std::unique_ptr<bridge::BridgeServer> bridge_;
  std::unique_ptr<http::OperatorAccess> access_;
  std::unique_ptr<http::Api> api_;
  std::unique_ptr<http::HttpServer> http_;
  std::thread thread_;
  unsigned short bridge_port_ = 0, http_port_ = 0;
  std::string web_url_;    ///< config.service.web_url
  std::mutex path_mutex_;  // guards published_path_ (status listeners run on several threads)
  std::vector<Eigen::Vector2d> published_path_;
};

}  // namespace holonav::tools
