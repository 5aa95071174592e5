// holonav on the robot: the HoloNav service registered with NAOqi as "HoloNav", so that
// Choregraphe's Python boxes call it through session.service("HoloNav").
//   holonav --config /home/nao/.local/share/PackageManager/apps/holonav/holonav.json
//           [--qi-url tcp://127.0.0.1:9559]
// Built only with -DHOLONAV_WITH_NAOQI=ON (NAOqi C++ SDK); see naoqi_robot.h. The methods are
// service/methods.h's kServiceMethods; each error Status becomes a qi error (a Python
// RuntimeError with the message), never a crash.

#include <atomic>
#include <boost/make_shared.hpp>
#include <filesystem>
#include <qi/anyobject.hpp>
#include <qi/applicationsession.hpp>
#include <qi/log.hpp>
#include <stdexcept>
#include <thread>

#include "sdk/naoqi/naoqi_robot.h"
#include "service/holonav_service.h"
#include "service/service_config.h"
#include "service/status_json.h"
#include "tools/service_host.h"

qiLogCategory("HoloNav");

namespace holonav::naoqi {

/// The qi face of the service: typed methods that forward to HoloNavService.
class HoloNavQi {
 public:
  explicit HoloNavQi(service::HoloNavService& service) : service_(service) {}

  void calibrate(const std::string& method) { Check(service_.Calibrate(method)); }
  void cancelCalibration() { Check(service_.CancelCalibration()); }
  std::string getCalibration() {
    return service::CalibrationToJson(service_.GetCalibration()).dump();
  }
  std::string getPairingCode() { return Value(service_.GetPairingCode()); }
  std::string setInitialPose(float x, float y, float theta) {
    return service::AlignmentToJson(Value(service_.SetInitialPose(x, y, theta))).dump();
  }
  void navigateTo(float x, float y, float theta) { Check(service_.NavigateTo(x, y, theta)); }
  void stop() { Check(service_.Stop()); }
  std::vector<float> getRobotPositionInMap() {
    const Eigen::Vector3d p = Value(service_.GetRobotPositionInMap());
    return {static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z())};
  }
  std::string getStatus() { return service::StatusToJson(service_.GetStatus()).dump(); }

 private:
  static void Check(const Status& s) {
    if (!s.ok) throw std::runtime_error(s.message);
  }
  template <class T>
  static T Value(Result<T> r) {
    if (!r) throw std::runtime_error(r.error());
    return std::move(r).value();
  }
  service::HoloNavService& service_;
};

}  // namespace holonav::naoqi

QI_REGISTER_OBJECT(holonav::naoqi::HoloNavQi, calibrate, cancelCalibration, getCalibration,
                   getPairingCode, setInitialPose, navigateTo, stop, getRobotPositionInMap,
                   getStatus)

int main(int argc, char** argv) {
  using namespace holonav;
  qi::ApplicationSession app(argc, argv);
  std::string config_path;
  for (int i = 1; i + 1 < argc; ++i) {
    if (std::string(argv[i]) == "--config") config_path = argv[i + 1];
  }
  if (config_path.empty()) {
    std::fprintf(stderr, "holonav: --config F is required on the robot\n");
    return 2;
  }
  auto config = service::LoadConfig(config_path);
  if (!config) {
    std::fprintf(stderr, "holonav: config: %s\n", config.error().c_str());
    return 2;
  }
  for (const std::string& file :
       {config->service.calibration_path, config->token_path, config->operator_key_path}) {
    std::error_code ec;  // the state files' folder (kept across package updates)
    std::filesystem::create_directories(std::filesystem::path(file).parent_path(), ec);
  }
  try {
    app.startSession();
    qi::SessionPtr session = app.session();
    naoqi::NaoqiMotion motion(session);
    naoqi::NaoqiMemory memory(session);
    naoqi::NaoqiTablet tablet(session);
    naoqi::SteadyRobotClock clock;
    service::ServiceOptions options = config->service;
    // Login links for other devices name the robot's own address (the tablet's is internal).
    if (config->http.public_url.empty()) {
      config->http.public_url =
          "http://" + tablet.robotIp() + ":" + std::to_string(config->http.port);
    }
    service::Robot robot{motion,
                         memory,
                         tablet,
                         clock,
                         [&motion] {
                           motion.stopMove();
                           motion.killTasksUsingResources({"Head"});
                         },
                         nullptr};
    auto created = service::HoloNavService::Create(robot, options);
    if (!created) {
      std::fprintf(stderr, "holonav: %s\n", created.error().c_str());
      return 1;
    }
    std::unique_ptr<service::HoloNavService> holonav = std::move(created).value();
    // The tablet opens the page at the head's address on its internal link, with the key.
    auto host = tools::ServiceHost::Start(
        *holonav, *config, [&clock] { return clock.Now(); }, &tablet, "198.18.0.1");
    if (!host) {
      std::fprintf(stderr, "holonav: %s\n", host.error().c_str());
      return 1;
    }
    session->registerService("HoloNav", boost::make_shared<naoqi::HoloNavQi>(*holonav));
    qiLogInfo() << "HoloNav: bridge on port " << (*host)->BridgePort() << ", web page on port "
                << (*host)->HttpPort();
    std::atomic<bool> stop{false};
    std::thread robot_loop([&] { holonav->Run(stop); });
    app.run();  // until the session ends or SIGTERM
    stop = true;
    robot_loop.join();
    (*host)->Shutdown();
    motion.stopMove();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "holonav: %s\n", e.what());
    return 1;
  }
  return 0;
}
