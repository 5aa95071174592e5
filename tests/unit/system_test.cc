// The whole system over real sockets, in real time (the bridge issue's disconnect path): the
// simulated companion app streams to the service over the websocket; a subscriber (a plain
// Beast client, as roslibjs would be) watches /holonav/status. When the app drops its
// connection, the status says localization is lost within 200 ms; when it reconnects, the
// same service localizes again without restarting anything.
#include <gtest/gtest.h>

#include <boost/asio/connect.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/websocket.hpp>
#include <chrono>
#include <condition_variable>
#include <filesystem>
#include <thread>

#include "test_dir.h"
#include "tools/sim_system.h"

namespace holonav::tools {
namespace {

namespace beast = boost::beast;
namespace websocket = beast::websocket;
using tcp = boost::asio::ip::tcp;
using Clock = std::chrono::steady_clock;

/// A subscriber on its own thread: every /holonav/status message, with its arrival time.
class StatusWatcher {
 public:
  StatusWatcher(unsigned short port, const std::string& token) : ws_(io_) {
    tcp::resolver resolver(io_);
    boost::asio::connect(ws_.next_layer(), resolver.resolve("127.0.0.1", std::to_string(port)));
    ws_.handshake("127.0.0.1", "/?token=" + token);
    ws_.write(boost::asio::buffer(std::string(R"({"op":"subscribe","topic":"/holonav/status"})")));
    thread_ = std::thread([this] {
      beast::error_code error;
      while (true) {
        beast::flat_buffer buffer;
        ws_.read(buffer, error);
        if (error) return;  // the server closed at shutdown
        const auto m =
            nlohmann::json::parse(beast::buffers_to_string(buffer.data()), nullptr, false);
        if (!m.is_object() || m.value("topic", "") != "/holonav/status") continue;
        std::lock_guard<std::mutex> lock(mutex_);
        statuses_.push_back(
            {Clock::now(), nlohmann::json::parse(m["msg"]["data"].get<std::string>())});
        changed_.notify_all();
      }
    });
  }
  ~StatusWatcher() {
    if (thread_.joinable()) thread_.join();
  }
  /// The arrival time of the first status after `since` that satisfies `predicate`.
  std::optional<Clock::time_point> WaitFor(
      Clock::time_point since, const std::function<bool(const nlohmann::json&)>& predicate,
      double timeout_s) {
    std::unique_lock<std::mutex> lock(mutex_);
    std::optional<Clock::time_point> found;
    changed_.wait_for(lock, std::chrono::duration<double>(timeout_s), [&] {
      for (const auto& [t, s] : statuses_) {
        if (t >= since && predicate(s)) {
          found = t;
          return true;
        }
      }
      return false;
    });
    return found;
  }

 private:
  boost::asio::io_context io_;
  websocket::stream<tcp::socket> ws_;
  std::thread thread_;
  std::mutex mutex_;
  std::condition_variable changed_;
  std::vector<std::pair<Clock::time_point, nlohmann::json>> statuses_;
};

TEST(System, DisconnectGoesStaleWithin200msOverTheWebsocketAndReconnectResumes) {
  const std::string dir = holonav::testing::FreshTestDir();
  auto config = service::ConfigFromJson(
      {{"map", std::string(HOLONAV_SHARED_DATA) + "/maps/willow-2010-02-18-0.10.yaml"},
       {"calibration_file", dir + "/calibration.json"},
       {"token_file", dir + "/token"},
       {"bridge", {{"address", "127.0.0.1"}, {"port", 0}}},
       {"http",
        {{"address", "127.0.0.1"},
         {"port", 0},
         {"web_root", std::string(HOLONAV_SOURCE_DIR) + "/web"}}}},
      "");
  ASSERT_TRUE(config.ok()) << config.error();
  SimSystemOptions options;
  options.config = *config;
  options.sim.real_time = true;
  auto started = SimSystem::Start(options);
  ASSERT_TRUE(started.ok()) << started.error();
  SimSystem& system = **started;
  std::atomic<bool> stop{false};
  std::thread robot([&] {
    while (!stop) system.Step();
  });
  auto localization_is = [](const std::string& state) {
    return [state](const nlohmann::json& s) { return s["localization"]["state"] == state; };
  };
  {
    StatusWatcher watcher(system.BridgePort(), system.Token());
    ASSERT_TRUE(watcher.WaitFor(Clock::now(), localization_is("ok"), 30.0)) << "never localized";
    std::this_thread::sleep_for(std::chrono::milliseconds(500));

    const Clock::time_point dropped = Clock::now();
    system.DisconnectCompanion();
    const auto lost = watcher.WaitFor(dropped, localization_is("lost"), 2.0);
    ASSERT_TRUE(lost) << "the status never said lost";
    const double latency = std::chrono::duration<double>(*lost - dropped).count();
    std::printf("stale after %.0f ms\n", latency * 1000.0);
    EXPECT_LE(latency, 0.200) << "stale after " << latency << " s";
    EXPECT_GE(latency, 0.05) << "lost before the stale time: a different cause?";

    const Clock::time_point back = Clock::now();
    ASSERT_TRUE(system.ReconnectCompanion().ok);
    // Recovery is not what this test bounds (the stale time is): a deadline for a slow machine
    // (under ./run sanitize the whole system runs several times slower).
    EXPECT_TRUE(watcher.WaitFor(back, localization_is("ok"), 20.0)) << "no recovery";
    stop = true;
    robot.join();
    system.Shutdown();  // closes the watcher's connection too
  }
}

}  // namespace
}  // namespace holonav::tools
