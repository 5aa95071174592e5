#pragma once
// `holonav --robot tcp://HOST:9559`: the HoloNav service on a robot's NAOqi, either on the
// robot itself (the package runs `holonav --robot tcp://127.0.0.1:9559 --config F`) or on a PC
// beside it over the network (remote mode). The same code either way:
//   - connects a qi session to NAOqi (retrying every reconnect_period_s until it answers);
//   - runs the service over ALMotion / ALMemory / ALTabletService (sdk/naoqi/naoqi_robot.h),
//     its websocket bridge and web page (tools/service_host.h), and registers it with NAOqi as
//     the service "HoloNav" (sdk/naoqi/holonav_qi.h) for Choregraphe's boxes;
//   - when the session drops (NAOqi restarted, the network gone), the service stops navigation
//     and calibration and reports "robot_unavailable" with the reason; the session is made
//     again, subscriptions and the "HoloNav" registration restored, the robot told to stay
//     still, and the tablet shown the page again.
// No qi header here: holonav_main.cc includes this without GNU extensions.

#include <atomic>
#include <cstdio>
#include <string>

#include "service/service_config.h"

namespace holonav::naoqi {

struct RobotModeOptions {
  std::string url = "tcp://127.0.0.1:9559";  ///< NAOqi's address
  service::HoloNavConfig config;
  /// The address the robot's tablet reaches the page at. Empty: ALTabletService.robotIp(),
  /// the head's address on Pepper's internal tablet link (198.18.0.1). When remote, give the
  /// PC's address as the tablet sees it.
  std::string tablet_host;
  double reconnect_period_s = 1.0;  ///< between attempts to reach NAOqi
  double connect_timeout_s = 5.0;   ///< per attempt
};

/// Runs until `stop` is set. Lines for the log go to `log` (one per state change: connected,
/// lost, back). Exit status: 0 when stopped, 1 when the service could not start (the error on
/// `log`).
int RunRobotMode(const RobotModeOptions& options, const std::atomic<bool>& stop, std::FILE* log);

}  // namespace holonav::naoqi
