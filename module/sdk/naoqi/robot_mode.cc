#include "sdk/naoqi/robot_mode.h"

#include <boost/make_shared.hpp>
#include <chrono>
#include <filesystem>
#include <mutex>
#include <qi/anyobject.hpp>
#include <qi/session.hpp>
#include <thread>

#include "sdk/naoqi/holonav_qi.h"
#include "sdk/naoqi/naoqi_robot.h"
#include "service/holonav_service.h"
#include "tools/service_host.h"

namespace holonav::naoqi {

namespace {

void Sleep(double seconds) { std::this_thread::sleep_for(std::chrono::duration<double>(seconds)); }

/// Registers "HoloNav" on the link's current session; false (with a log line) when refused.
bool RegisterService(NaoqiLink& link, HoloNavQi& face, std::FILE* log) {
  qi::SessionPtr session = link.Session();
  if (!session) return false;
  try {
    qi::AnyObject object = qi::AnyObject(boost::shared_ptr<HoloNavQi>(&face, [](HoloNavQi*) {}));
    session->registerService("HoloNav", object).value(5000);
    return true;
  } catch (const std::exception& e) {
    std::fprintf(log, "holonav: NAOqi refused the service \"HoloNav\": %s\n", e.what());
    std::fflush(log);
    return false;
  }
}

}  // namespace

int RunRobotMode(const RobotModeOptions& options, const std::atomic<bool>& stop, std::FILE* log) {
  const service::HoloNavConfig& config = options.config;
  for (const std::string& file :
       {config.service.calibration_path, config.token_path, config.operator_key_path}) {
    std::error_code ec;  // the state files' folder (kept across package updates)
    const auto parent = std::filesystem::path(file).parent_path();
    if (!parent.empty()) std::filesystem::create_directories(parent, ec);
  }
  NaoqiLink link(options.url);
  std::atomic<bool> lost{false};
  std::mutex lost_mutex;
  std::string lost_reason;
  link.SetOnDisconnected([&](const std::string& reason) {
    {
      std::lock_guard<std::mutex> lock(lost_mutex);
      lost_reason = reason;
    }
    lost = true;
  });

  // Wait for NAOqi (the robot may still be booting).
  std::string last_error;
  while (!stop) {
    const Status connected = link.Connect(options.connect_timeout_s);
    if (connected.ok) break;
    if (connected.message != last_error) {
      std::fprintf(log, "holonav: %s; retrying every %.0f s\n", connected.message.c_str(),
                   options.reconnect_period_s);
      std::fflush(log);
      last_error = connected.message;
    }
    Sleep(options.reconnect_period_s);
  }
  if (stop) return 0;
  std::fprintf(log, "holonav: connected to NAOqi at %s\n", options.url.c_str());

  NaoqiMotion motion(link);
  NaoqiMemory memory(link);
  NaoqiTablet tablet(link);
  SteadyRobotClock clock;
  // The tablet reaches the page at the robot's address on its own link: ALTabletService's
  // robotIp() (198.18.0.1 on Pepper), unless told otherwise.
  std::string tablet_host = options.tablet_host;
  if (tablet_host.empty()) {
    try {
      tablet_host = tablet.robotIp();
    } catch (const std::exception& e) {
      std::fprintf(log, "holonav: ALTabletService.robotIp: %s; the tablet uses 198.18.0.1\n",
                   e.what());
      tablet_host = "198.18.0.1";
    }
  }
  auto stop_robot = [&motion] {
    try {
      motion.stopMove();
      motion.killTasksUsingResources({"Head"});
    } catch (const std::exception&) {  // NAOqi is gone: the robot has stopped with it
    }
  };
  service::Robot robot{motion, memory, tablet, clock, stop_robot, nullptr};
  auto created = service::HoloNavService::Create(robot, config.service);
  if (!created) {
    std::fprintf(log, "holonav: %s\n", created.error().c_str());
    return 1;
  }
  std::unique_ptr<service::HoloNavService> holonav = std::move(created).value();
  auto host = tools::ServiceHost::Start(
      *holonav, config, [&clock] { return clock.Now(); }, &tablet, tablet_host);
  if (!host) {
    std::fprintf(log, "holonav: %s\n", host.error().c_str());
    return 1;
  }
  HoloNavQi face(*holonav);
  RegisterService(link, face, log);
  std::fprintf(log,
               "holonav: the service \"HoloNav\" runs; bridge on port %u, web page on port %u\n",
               (*host)->BridgePort(), (*host)->HttpPort());
  std::fflush(log);

  std::atomic<bool> loop_stop{false};
  std::thread robot_loop([&] { holonav->Run(loop_stop); });
  while (!stop) {
    if (!lost) {
      Sleep(0.05);
      continue;
    }
    std::string reason;
    {
      std::lock_guard<std::mutex> lock(lost_mutex);
      reason = lost_reason;
    }
    holonav->OnRobotUnavailable("NAOqi connection lost (" + reason + "); reconnecting");
    std::fprintf(log, "holonav: NAOqi connection lost (%s); the robot is stopped; reconnecting\n",
                 reason.c_str());
    std::fflush(log);
    lost = false;  // before connecting: a new session that drops at once is noticed
    while (!stop && !link.Connect(options.connect_timeout_s).ok) Sleep(options.reconnect_period_s);
    if (stop) break;
    try {
      memory.Resubscribe();
    } catch (const std::exception& e) {
      std::fprintf(log, "holonav: ALMemory subscriptions: %s\n", e.what());
    }
    RegisterService(link, face, log);
    stop_robot();  // a new NAOqi: the robot stays where it is until a new goal
    (*host)->ShowOnTablet(tablet, tablet_host);
    std::fprintf(log, "holonav: connected to NAOqi again at %s\n", options.url.c_str());
    std::fflush(log);
  }
  loop_stop = true;
  robot_loop.join();
  (*host)->Shutdown();
  stop_robot();
  link.Close();
  return 0;
}

}  // namespace holonav::naoqi
