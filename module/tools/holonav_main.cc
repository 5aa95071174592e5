// holonav: the HoloNav service. For now (the service issue grows it), `holonav --sim` runs the
// HoloLens bridge with the simulated Pepper and the simulated companion app:
//   holonav --sim [--port 9090] [--seconds S] [--token-file F] [--frames ros-sharp|roslibjs]
//                 [--seed N] [--fast] [--no-companion]
// The bridge listens on --port (rosbridge v2; any ROS# / roslibjs client may connect with the
// token in F). The simulated app streams the simulated HoloLens to it over loopback; the
// localizer turns each pose into the foot's pose, published on /holonav/device_pose and
// /holonav/foot_pose. Prints one line a second. With --no-companion no app is simulated: an
// outside client (ROS#, roslibjs, the Node tests) is the device. Exit status: 0 done,
// 1 failed, 2 bad usage.

#include <atomic>
#include <boost/asio/io_context.hpp>
#include <boost/asio/post.hpp>
#include <cmath>
#include <cstdio>
#include <future>
#include <thread>

#include "companion-sim/companion_app.h"
#include "geometry/rigid_transform.h"
#include "io/pose_json.h"
#include "localization/localizer.h"
#include "sdk/sim/sim_world.h"
#include "server/server.h"
#include "tools/args.h"
#include "tools/tool_main.h"

namespace holonav {
namespace {

constexpr const char* kTool = "holonav";
constexpr const char* kUsage =
    "usage: holonav --sim [--port 9090] [--seconds S] [--token-file F] [--frames "
    "ros-sharp|roslibjs] [--seed N] [--fast]\n";

int Main(int argc, char** argv) {
  auto args = tools::Args::Parse(argc, argv, 1, {"port", "seconds", "token-file", "frames", "seed"},
                                 {"sim", "fast", "no-companion", "help"});
  if (!args) return tools::Usage(kTool, args.error(), kUsage);
  if (args->Has("help")) {
    std::printf("%s", kUsage);
    return 0;
  }
  if (!args->Has("sim")) {
    return tools::Usage(
        kTool, "only --sim is available on a PC: the NAOqi adapter needs the NAOqi SDK", kUsage);
  }
  auto port = args->Integer("port", 9090);
  if (!port || *port < 0 || *port > 65535)
    return tools::Usage(kTool, "--port must be in [0, 65535]", kUsage);
  auto seconds = args->Number("seconds", 0.0);
  if (!seconds || *seconds < 0)
    return tools::Usage(kTool, "--seconds must be >= 0 (0: run until stopped)", kUsage);
  auto seed = args->Integer("seed", 1);
  if (!seed || *seed < 0) return tools::Usage(kTool, "--seed must be >= 0", kUsage);
  const std::string frames = args->Get("frames", "ros-sharp");
  if (frames != "ros-sharp" && frames != "roslibjs")
    return tools::Usage(kTool, "--frames must be ros-sharp or roslibjs", kUsage);

  auto pairing = bridge::Pairing::Open({args->Get("token-file", "holonav-token"), 300.0, 5});
  if (!pairing) return tools::Fail(kTool, pairing.error());
  boost::asio::io_context io;
  sim::SimWorldOptions world_options;
  world_options.SetSeed(static_cast<std::uint64_t>(*seed));
  world_options.pepper.real_time = !args->Has("fast");
  sim::SimWorld world(world_options);

  // The localizer lives on the bridge's thread; robot samples are posted to it.
  localization::LocalizerOptions localizer_options;
  localizer_options.tilt_pivot_in_foot = localization::kPepperHipPivotInFoot;
  localization::Localizer localizer(world.hololens.Options().head_T_device, localizer_options);
  localizer.SetMapTWorld(world.hololens.Options().MapTWorld());
  std::atomic<int> device_poses{0};
  localization::FootPose last_foot;
  std::unique_ptr<bridge::BridgeServer> server;
  bridge::ServerOptions server_options;
  server_options.port = static_cast<unsigned short>(*port);
  const double start = world.pepper.Now();
  server = std::make_unique<bridge::BridgeServer>(
      io, server_options, pairing.value(), [&] { return world.pepper.Now(); },
      [&](const bridge::Inbound& in) {
        if (in.kind != bridge::Inbound::Kind::kDevicePose) return;
        ++device_poses;
        server->Broadcast("/holonav/device_pose", bridge::PoseStampedToJson(in.pose));
        localization::DeviceSample sample;
        sample.stamp = in.pose.stamp_s;
        sample.received = world.pepper.Now();
        sample.world_T_device = in.pose.world_T_device;
        localizer.AddDeviceSample(sample);
        for (const auto& foot : localizer.TakeReady()) {
          last_foot = foot;
          bridge::PoseStamped out{foot.robot_time, "map", foot.map_T_foot};
          server->Broadcast("/holonav/foot_pose", bridge::PoseStampedToJson(out));
        }
      });
  if (Status s = server->Start(); !s.ok) return tools::Fail(kTool, s.message);
  std::thread bridge_thread([&] { io.run(); });
  std::printf(
      "holonav --sim: the bridge listens on port %u (token in %s); simulated companion app: %s "
      "frames\n",
      server->Port(), args->Get("token-file", "holonav-token").c_str(), frames.c_str());

  bridge::CompanionOptions app_options;
  app_options.port = server->Port();
  app_options.token = pairing->Token();
  app_options.ros_sharp_frames = frames == "ros-sharp";
  bridge::CompanionApp app(app_options);
  if (!args->Has("no-companion")) {
    if (Status s = app.Connect(); !s.ok) {
      boost::asio::post(io, [&] { server->Stop(); });
      bridge_thread.join();
      return tools::Fail(kTool, s.message);
    }
    world.hololens.SetListener([&](const sim::DeviceMeasurement& m) { app.PublishPose(m.sample); });
  }
  double next_robot = 0.0, next_print = start + 1.0;
  world.pepper.AddStepListener([&](double now) {
    if (now + 1e-9 < next_robot) return;
    next_robot = now + 0.01;
    const localization::RobotSample r{now, world.pepper.MeasuredHeadTFoot(),
                                      world.pepper.OdomTFoot()};
    boost::asio::post(io, [&localizer, r] { localizer.AddRobotSample(r); });
  });
  world.pepper.wakeUp();
  // The robot looks around and turns slowly, so that there is something to localize.
  world.pepper.AddStepListener([&](double now) {
    world.pepper.setAngles({"HeadYaw"}, {0.5 * std::sin(0.5 * now)}, 0.3);
    world.pepper.move(0.0, 0.0, 0.2);
  });
  while (*seconds <= 0.0 || world.pepper.Now() - start < *seconds) {
    world.pepper.Step();
    if (world.pepper.Now() >= next_print) {
      next_print += 1.0;
      std::promise<localization::FootPose> foot;
      boost::asio::post(io, [&] { foot.set_value(last_foot); });
      const localization::FootPose f = foot.get_future().get();
      const Eigen::Isometry3d truth = world.pepper.TrueMapTFoot();
      std::printf(
          "t=%5.1f s  %d device poses  foot (%.3f, %.3f, %5.1f deg) %s  truth (%.3f, %.3f)\n",
          world.pepper.Now() - start, device_poses.load(), f.x, f.y, f.yaw * 180 / M_PI,
          localization::StateName(f.state), truth.translation().x(), truth.translation().y());
      std::fflush(stdout);
    }
  }
  app.Close();
  boost::asio::post(io, [&] { server->Stop(); });
  bridge_thread.join();
  return 0;
}

}  // namespace
}  // namespace holonav

int main(int argc, char** argv) {
  return holonav::tools::RunTool(holonav::kTool, [&] { return holonav::Main(argc, argv); });
}
