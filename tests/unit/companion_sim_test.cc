// The simulated companion app streams the simulated HoloLens to the bridge over a real
// loopback websocket, in ROS# frames (binary, 1024-byte fragments; paired by code) and in
// roslibjs frames (text; the token in the URL): the robot receives exactly the sim's poses.
#include <gtest/gtest.h>

#include <boost/asio/io_context.hpp>
#include <chrono>
#include <future>
#include <mutex>
#include <thread>

#include "companion-sim/companion_app.h"
#include "geometry/rigid_transform.h"
#include "sdk/sim/sim_world.h"
#include "server/server.h"
#include "test_dir.h"

namespace holonav::bridge {
namespace {

TEST(CompanionSim, StreamsTheSimulatedHoloLensInBothFrameStyles) {
  for (bool ros_sharp : {true, false}) {
    boost::asio::io_context io;
    const std::string path = holonav::testing::FreshTestDir() + "/companion-token";
    std::remove(path.c_str());
    auto pairing = Pairing::Open({path, 300.0, 5});
    ASSERT_TRUE(pairing.ok());
    std::mutex mutex;
    std::vector<PoseStamped> received;
    ServerOptions options;
    options.address = "127.0.0.1";
    options.port = 0;
    BridgeServer server(
        io, options, pairing.value(), [] { return 0.0; },
        [&](const Inbound& in) {
          if (in.kind != Inbound::Kind::kDevicePose) return;
          std::lock_guard<std::mutex> lock(mutex);
          received.push_back(in.pose);
        });
    ASSERT_TRUE(server.Start().ok);
    std::thread thread([&] { io.run(); });

    CompanionOptions app_options;
    app_options.port = server.Port();
    app_options.ros_sharp_frames = ros_sharp;
    if (ros_sharp) {
      std::promise<std::string> code;
      boost::asio::post(io, [&] { code.set_value(*pairing->NewCode(0.0)); });
      app_options.pairing_code = code.get_future().get();
    } else {
      app_options.token = pairing->Token();
    }
    CompanionApp app(app_options);
    const Status connected = app.Connect();
    ASSERT_TRUE(connected.ok) << connected.message;
    EXPECT_EQ(app.Token(), pairing->Token());

    sim::SimWorldOptions world_options;
    world_options.SetSeed(ros_sharp ? 1 : 2);
    sim::SimWorld world(world_options);
    std::vector<localization::DeviceSample> sent;
    world.hololens.SetListener([&](const sim::DeviceMeasurement& m) {
      sent.push_back(m.sample);
      EXPECT_TRUE(app.PublishPose(m.sample).ok);
    });
    world.pepper.wakeUp();
    world.pepper.move(0.2, 0.0, 0.3);
    world.pepper.Advance(1.0);
    EXPECT_TRUE(app.Replies().empty());  // nothing was refused; also: everything was read
    app.Close();
    boost::asio::post(io, [&] { server.Stop(); });
    thread.join();

    ASSERT_GT(sent.size(), 50u);
    ASSERT_EQ(received.size(), sent.size()) << (ros_sharp ? "ROS# frames" : "roslibjs frames");
    for (std::size_t i = 0; i < sent.size(); ++i) {
      EXPECT_NEAR(received[i].stamp_s, sent[i].stamp, 1e-6);
      EXPECT_LT(
          (received[i].world_T_device.translation() - sent[i].world_T_device.translation()).norm(),
          1e-9);
      EXPECT_LT(geometry::AngleBetween(geometry::RotationOf(received[i].world_T_device),
                                       geometry::RotationOf(sent[i].world_T_device)),
                1e-9);
    }
  }
}

}  // namespace
}  // namespace holonav::bridge
