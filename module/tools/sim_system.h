#pragma once
// The whole HoloNav system on a PC, as `holonav --sim` runs it: the service on the simulated
// Pepper, the rosbridge websocket server for the companion app, the simulated companion app
// (a real websocket client over loopback), and the web page's HTTP server.
//   threads: the caller's (the robot loop: Step), one for the websocket and HTTP servers.
// Tests and the headless demo build it in process; the executable adds the command line.

#include <atomic>
#include <memory>
#include <mutex>

#include "common/result.h"
#include "service/service_config.h"
#include "service/sim_service.h"
#include "tools/service_host.h"
#include "tools/sim_companion.h"

namespace holonav::tools {

struct SimSystemOptions {
  service::HoloNavConfig config;  ///< ports 0: pick free ones (tests)
  service::SimServiceOptions sim;
  bool companion = true;  ///< simulate the companion app (else an outside client is)
  /// The app connects only when given a pairing code (ReconnectCompanion(code)), as a first
  /// pairing does; otherwise at start, with the robot's token.
  bool companion_waits_for_code = false;
  bool ros_sharp_frames = true;  ///< the app's frames: ROS# binary fragments, or roslibjs text
  double floor_period_s = 1.0;   ///< the app republishes the floor plane this often
};

class SimSystem {
 public:
  /// Starts the servers, connects the app. Errors name what failed.
  static Result<std::unique_ptr<SimSystem>> Start(const SimSystemOptions& options);
  ~SimSystem();

  service::SimService& Sim() { return *sim_; }
  service::HoloNavService& Service() { return sim_->Service(); }
  unsigned short BridgePort() const { return host_->BridgePort(); }
  unsigned short HttpPort() const { return host_->HttpPort(); }
  std::string Token() const { return host_->Token(); }
  std::string OperatorKey() const { return host_->OperatorKey(); }
  /// The page on loopback with the key (what the simulated tablet shows): one click logs in.
  std::string PageUrl() const { return host_->PageUrl("127.0.0.1"); }

  /// One robot-loop period (the caller's thread).
  void Step() { sim_->Service().Step(); }
  /// The app drops its connection (a device going away), or connects again: with the token
  /// it holds, or (a first pairing) by exchanging a pairing code the page showed.
  void DisconnectCompanion();
  Status ReconnectCompanion(const std::string& pairing_code = "");
  /// Called with every measurement the simulated HoloLens sends (truth included), on the
  /// robot's thread: the demo's ground truth.
  void SetMeasurementTap(std::function<void(const sim::DeviceMeasurement&)> tap) {
    app_->SetTap(std::move(tap));
  }
  /// Stops the servers and joins their thread (also done by the destructor); stop calling
  /// Step first.
  void Shutdown();

 private:
  SimSystem() = default;

  SimSystemOptions options_;
  std::unique_ptr<service::SimService> sim_;
  std::unique_ptr<ServiceHost> host_;
  std::atomic<double> robot_now_{0.0};  ///< the robot clock, for the servers' thread
  std::unique_ptr<SimCompanion> app_;   ///< the simulated app (connected when options_.companion)
};

}  // namespace holonav::tools
