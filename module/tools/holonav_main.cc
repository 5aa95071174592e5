// holonav: the HoloNav service.
//   holonav --sim [--config F] [--map M.yaml] [--web-root DIR] [--port 9090] [--http-port 8080]
//   [--state-dir D]
//                 [--token-file F] [--seconds S] [--seed N] [--fast] [--no-companion]
//                 [--frames ros-sharp|roslibjs] [--allow-origin O1,O2]
//   holonav --robot tcp://HOST:9559 [--config F] [--tablet-host H] [the ports and files above]
//     the service on a robot's NAOqi (sdk/naoqi/robot_mode.h): on the robot (the package runs
//     it with tcp://127.0.0.1:9559), or on a PC beside it (remote mode). Needs a build with
//     -DHOLONAV_WITH_NAOQI=ON (./run does that).
// --sim runs the whole system on a PC: the simulated Pepper (the mocked SDK) with the
// simulated HoloLens, the simulated companion app over a loopback websocket (rosbridge v2 on
// --port; any ROS# / roslibjs client may connect with the token), the service and its web page.
// With --no-companion no app is simulated: an outside client is the device. The config file
// (docs/config.md) sets the map, ports, files and limits; flags override it. State files (the
// calibration, the app's token) live in --state-dir (default: the current folder). --web-root
// serves the page from DIR (default: the config's http.web_root, else this build's web/).
// --allow-origin adds browser origins the bridge accepts (a web viewer such as Foxglove's, or a
// roslibjs page served elsewhere; the config's bridge.allowed_origins). --fast runs the
// simulation at ten times the wall clock. Prints one status line a second. Stops
// after --seconds (0: on SIGINT / SIGTERM). Exit status: 0 done, 1 failed, 2 bad usage or config.

#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <thread>

#include "geometry/rigid_transform.h"
#include "service/service_config.h"
#include "tools/args.h"
#include "tools/sim_system.h"
#include "tools/tool_main.h"
#ifdef HOLONAV_WITH_NAOQI
#include "sdk/naoqi/robot_mode.h"
#endif

namespace holonav {
namespace {

constexpr const char* kTool = "holonav";
constexpr const char* kUsage =
    "usage: holonav --sim [--config F] [--map M.yaml] [--web-root DIR] [--port 9090] [--http-port "
    "8080]\n"
    "                     [--state-dir D] [--token-file F] [--seconds S] [--seed N] [--fast]\n"
    "                     [--no-companion] [--frames ros-sharp|roslibjs] [--allow-origin O1,O2]\n"
    "       holonav --robot tcp://HOST:9559 [--config F] [--map M.yaml] [--web-root DIR] [--port "
    "9090]\n"
    "                     [--http-port 8080] [--state-dir D] [--token-file F] [--tablet-host H]\n"
    "                     [--allow-origin O1,O2]   (a build with -DHOLONAV_WITH_NAOQI=ON)\n";

volatile std::sig_atomic_t g_stop = 0;
void OnSignal(int) { g_stop = 1; }

int Main(int argc, char** argv) {
  auto args = tools::Args::Parse(
      argc, argv, 1,
      {"config", "map", "web-root", "port", "http-port", "state-dir", "token-file", "seconds",
       "seed", "frames", "allow-origin", "robot", "tablet-host"},
      {"sim", "fast", "no-companion", "help"});
  if (!args) return tools::Usage(kTool, args.error(), kUsage);
  if (args->Has("help")) {
    std::printf("%s", kUsage);
    return 0;
  }
  const bool robot = args->Has("robot");
  if (args->Has("sim") == robot) return tools::Usage(kTool, "give --sim or --robot URL", kUsage);
#ifndef HOLONAV_WITH_NAOQI
  if (robot) {
    return tools::Usage(kTool,
                        "--robot needs the NAOqi adapter: this build has none (configure with "
                        "-DHOLONAV_WITH_NAOQI=ON, as ./run does)",
                        kUsage);
  }
#endif
  // The config: the file, or the defaults with the shared willow map.
  service::HoloNavConfig config;
  if (args->Has("config")) {
    auto loaded = service::LoadConfig(args->Get("config", ""));
    if (!loaded) return tools::Usage(kTool, "config: " + loaded.error(), kUsage);
    config = *loaded;
  } else {
    auto defaults = service::ConfigFromJson({{"map", args->Get("map", HOLONAV_DEFAULT_MAP)},
                                             {"http", {{"web_root", HOLONAV_WEB_ROOT}}}},
                                            "");
    if (!defaults) return tools::Usage(kTool, defaults.error(), kUsage);
    config = *defaults;
  }
  if (args->Has("map")) config.service.map_yaml = args->Get("map", "");
  if (args->Has("web-root")) config.http.web_root = args->Get("web-root", "");
  const std::string state_dir = args->Get("state-dir", ".");
  if (!args->Has("config")) {
    config.service.calibration_path = state_dir + "/holonav-calibration.json";
    config.token_path = state_dir + "/holonav-token";
    config.operator_key_path = state_dir + "/holonav-operator-key";
  }
  if (args->Has("token-file")) config.token_path = args->Get("token-file", "");
  for (std::string origins = args->Get("allow-origin", ""); !origins.empty();) {
    const auto comma = origins.find(',');
    const std::string origin = origins.substr(0, comma);
    if (origin.rfind("http://", 0) != 0 && origin.rfind("https://", 0) != 0)
      return tools::Usage(kTool, "--allow-origin: " + origin + " is not an http(s) origin", kUsage);
    config.bridge.allowed_origins.push_back(origin);
    origins = comma == std::string::npos ? "" : origins.substr(comma + 1);
  }
  auto port = args->Integer("port", config.bridge.port);
  if (!port || *port < 0 || *port > 65535)
    return tools::Usage(kTool, "--port must be in [0, 65535]", kUsage);
  config.bridge.port = static_cast<int>(*port);
  auto http_port = args->Integer("http-port", config.http.port);
  if (!http_port || *http_port < 0 || *http_port > 65535)
    return tools::Usage(kTool, "--http-port must be in [0, 65535]", kUsage);
  config.http.port = static_cast<int>(*http_port);
  std::signal(SIGINT, OnSignal);
  std::signal(SIGTERM, OnSignal);
  if (robot) {
#ifdef HOLONAV_WITH_NAOQI
    const std::string url = args->Get("robot", "");
    if (url.rfind("tcp://", 0) != 0 && url.rfind("tcps://", 0) != 0)
      return tools::Usage(kTool, "--robot: " + url + " is not a NAOqi URL (tcp://HOST:9559)",
                          kUsage);
    naoqi::RobotModeOptions robot_options;
    robot_options.url = url;
    robot_options.config = config;
    robot_options.tablet_host = args->Get("tablet-host", robot_options.tablet_host);
    std::atomic<bool> stop{false};
    std::thread watch([&stop] {  // the signal handler only sets g_stop
      while (!g_stop) std::this_thread::sleep_for(std::chrono::milliseconds(50));
      stop = true;
    });
    const int status = naoqi::RunRobotMode(robot_options, stop, stdout);
    g_stop = 1;
    watch.join();
    return status;
#endif
  }
  auto seconds = args->Number("seconds", 0.0);
  if (!seconds || *seconds < 0)
    return tools::Usage(kTool, "--seconds must be >= 0 (0: run until stopped)", kUsage);
  auto seed = args->Integer("seed", 1);
  if (!seed || *seed < 0) return tools::Usage(kTool, "--seed must be >= 0", kUsage);
  const std::string frames = args->Get("frames", "ros-sharp");
  if (frames != "ros-sharp" && frames != "roslibjs")
    return tools::Usage(kTool, "--frames must be ros-sharp or roslibjs", kUsage);

  tools::SimSystemOptions options;
  options.config = config;
  options.sim.seed = static_cast<std::uint64_t>(*seed);
  options.sim.real_time = !args->Has("fast");
  options.sim.time_scale = 10.0;  // --fast: ten times the wall clock, so the servers keep up
  options.companion = !args->Has("no-companion");
  options.ros_sharp_frames = frames == "ros-sharp";
  auto system = tools::SimSystem::Start(options);
  if (!system) return tools::Fail(kTool, system.error());
  tools::SimSystem& s = **system;
  std::printf(
      "holonav --sim: the bridge listens on port %u (token in %s); simulated companion app: %s\n",
      s.BridgePort(), config.token_path.c_str(),
      options.companion ? frames.c_str() : "none (--no-companion)");
  // The login URL: the page logs in with the key in its fragment (docs/api.md).
  if (s.HttpPort() != 0) std::printf("holonav --sim: open %s\n", s.PageUrl().c_str());
  std::fflush(stdout);

  sim::SimPepper& pepper = s.Sim().World().pepper;
  const double start = pepper.Now();
  double next_print = start + 1.0;
  while (!g_stop && (*seconds <= 0.0 || pepper.Now() - start < *seconds)) {
    s.Step();
    if (pepper.Now() < next_print) continue;
    next_print += 1.0;
    const service::ServiceStatus status = s.Service().GetStatus();
    const Eigen::Isometry3d truth = pepper.TrueMapTFoot();
    std::printf("t=%6.1f s  %-18s %s  localization %s", pepper.Now() - start, status.state.c_str(),
                status.reason.c_str(), status.localization.state.c_str());
    if (status.localization.map_T_foot) {
      const Eigen::Vector3d& p = *status.localization.map_T_foot;
      std::printf("  foot (%.2f, %.2f, %.0f deg)  truth (%.2f, %.2f)", p.x(), p.y(),
                  p.z() * 180.0 / M_PI, truth.translation().x(), truth.translation().y());
    }
    std::printf("\n");
    std::fflush(stdout);
  }
  s.Shutdown();
  return 0;
}

}  // namespace
}  // namespace holonav

int main(int argc, char** argv) {
  return holonav::tools::RunTool(holonav::kTool, [&] { return holonav::Main(argc, argv); });
}
