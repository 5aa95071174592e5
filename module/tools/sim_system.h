#pragma once
// The whole HoloNav system on a PC, as `holonav --sim` runs it: the service on the simulated
// Pepper, the rosbridge websocket server for the companion app, the simulated companion app
// (a real websocket client over loopback), and the web page's HTTP server.
//   threads: the caller's (the robot loop: Step), one for the websocket and HTTP servers.
// Tests and the headless demo build it in process; the executable adds the command line.

#include <atomic>
#include <boost/asio/io_context.hpp>
#include <memory>
#include <mutex>
#include <thread>

#include "common/result.h"
#include "companion-sim/companion_app.h"
#include "protocol/pairing.h"
#include "server/server.h"
#include "service/service_config.h"
#include "service/sim_service.h"

namespace holonav::tools {

struct SimSystemOptions {
  service::HoloNavConfig config;  ///< ports 0: pick free ones (tests)
  service::SimServiceOptions sim;
  bool companion = true;         ///< simulate the companion app (else an outside client is)
  bool ros_sharp_frames = true;  ///< the app's frames: ROS# binary fragments, or roslibjs text
  double floor_period_s = 1.0;   ///< the app republishes the floor plane this often
};

class SimSystem {
 public:
  /// Binds the servers, starts their thread, connects the app. Errors name what failed.
  static Result<std::unique_ptr<SimSystem>> Start(const SimSystemOptions& options);
  ~SimSystem();

  service::SimService& Sim() { return *sim_; }
  service::HoloNavService& Service() { return sim_->Service(); }
  unsigned short BridgePort() const { return bridge_port_; }
  unsigned short HttpPort() const { return http_port_; }
  std::string Token() const { return token_; }

  /// One robot-loop period (the caller's thread).
  void Step() { sim_->Service().Step(); }
  /// The app drops its connection (a device going away), or connects again.
  void DisconnectCompanion();
  Status ReconnectCompanion();
  /// Stops the servers and joins their thread (also done by the destructor).
  void Shutdown();

 private:
  SimSystem() = default;
  void PublishFromDevice(const sim::DeviceMeasurement& m);

  SimSystemOptions options_;
  std::unique_ptr<service::SimService> sim_;
  std::unique_ptr<bridge::Pairing> pairing_;
  std::string token_;
  boost::asio::io_context io_;
  std::unique_ptr<bridge::BridgeServer> bridge_;
  class Http;
  std::unique_ptr<Http> http_;
  std::thread io_thread_;
  unsigned short bridge_port_ = 0, http_port_ = 0;
  std::atomic<double> robot_now_{0.0};  ///< the robot clock, for the servers' thread

  std::mutex app_mutex_;  // guards app_ (the robot loop publishes, tests reconnect)
  std::unique_ptr<bridge::CompanionApp> app_;
  double next_floor_s_ = 0.0;
  bool last_tracking_ok_ = false;
  bool tracking_sent_ = false;
  std::mutex path_mutex_;  // guards published_path_ (status listeners run on several threads)
  std::vector<Eigen::Vector2d> published_path_;
};

}  // namespace holonav::tools
