// holonav-bench-bridge: the HoloLens bridge on loopback (issue: hololens-bridge).
//   holonav-bench-bridge [--flood N] [--seconds S]
// 1. 60 Hz with 20 subscribers: one device publishes PoseStamped at 60 Hz (roslibjs text
//    frames); the server converts it, runs the localizer on it (robot samples fed alongside)
//    and broadcasts /holonav/foot_pose; 20 clients subscribe. Latency is measured end to end,
//    from the device's send to the foot pose's arrival at each subscriber (the send time rides
//    in the pose's stamp): an upper bound of the server's receipt-to-foot-pose latency.
// 2. Flood: the device sends N poses as fast as it can; accepted poses per second on the
//    server's single thread, and the process's peak memory (VmHWM).

#include <atomic>
#include <boost/asio/connect.hpp>
#include <boost/asio/io_context.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/websocket.hpp>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <future>
#include <mutex>
#include <thread>

#include "geometry/rigid_transform.h"
#include "localization/localizer.h"
#include "server/server.h"
#include "stats.h"

namespace {

using namespace holonav;
namespace beast = boost::beast;
using tcp = boost::asio::ip::tcp;
using nlohmann::json;

double Now() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

long PeakKiB() {
  std::ifstream status("/proc/self/status");
  std::string line;
  while (std::getline(status, line)) {
    if (line.rfind("VmHWM:", 0) == 0) return std::atol(line.c_str() + 6);
  }
  return -1;
}

std::unique_ptr<beast::websocket::stream<tcp::socket>> Client(boost::asio::io_context& io,
                                                              unsigned short port,
                                                              const std::string& token) {
  auto ws = std::make_unique<beast::websocket::stream<tcp::socket>>(io);
  tcp::resolver resolver(io);
  boost::asio::connect(ws->next_layer(), resolver.resolve("127.0.0.1", std::to_string(port)));
  ws->handshake("127.0.0.1", "/?token=" + token);
  return ws;
}

std::string PoseMessage(double stamp) {
  const double secs = std::floor(stamp);
  return json{{"op", "publish"},
              {"topic", "/hololens/pose"},
              {"msg",
               {{"header",
                 {{"stamp",
                   {{"secs", static_cast<long long>(secs)},
                    {"nsecs", static_cast<long long>((stamp - secs) * 1e9)}}},
                  {"frame_id", "world"}}},
                {"pose",
                 {{"position", {{"x", 0.1}, {"y", 0.2}, {"z", 1.1}}},
                  {"orientation", {{"x", 0}, {"y", 0}, {"z", 0}, {"w", 1}}}}}}}}
      .dump();
}

}  // namespace

int main(int argc, char** argv) {
  int flood = 200000;
  double seconds = 10.0;
  for (int i = 1; i + 1 < argc; ++i) {
    if (std::strcmp(argv[i], "--flood") == 0) flood = std::max(1000, std::atoi(argv[i + 1]));
    if (std::strcmp(argv[i], "--seconds") == 0) seconds = std::max(1.0, std::atof(argv[i + 1]));
  }
  const std::string path = "/tmp/holonav-bench-bridge-token";
  std::remove(path.c_str());
  auto pairing = bridge::Pairing::Open({path, 300.0, 5});
  boost::asio::io_context io;
  localization::LocalizerOptions localizer_options;
  localizer_options.lag_compensation = false;
  localization::Localizer localizer(geometry::Translation(0.08, 0.03, 0.13), localizer_options);
  std::atomic<long> accepted{0};
  std::vector<double>
      server_latency_ms;  // frame read -> foot pose queued for every subscriber (server thread)
  std::unique_ptr<bridge::BridgeServer> server;
  bridge::ServerOptions options;
  options.address = "127.0.0.1";
  options.port = 0;
  server = std::make_unique<bridge::BridgeServer>(
      io, options, pairing.value(), Now, [&](const bridge::Inbound& in) {
        if (in.kind != bridge::Inbound::Kind::kDevicePose) return;
        ++accepted;
        const double now = Now();
        localizer.AddRobotSample(
            {now + 0.01, geometry::Translation(-0.04, 0.0, -0.99), Eigen::Isometry3d::Identity()});
        localization::DeviceSample d;
        d.stamp = in.pose.stamp_s;
        d.received = now;
        d.world_T_device = in.pose.world_T_device;
        localizer.AddDeviceSample(d);
        for (const auto& foot : localizer.TakeReady()) {
          // The device's send time (its stamp) travels on, so subscribers can time the whole path.
          server->Broadcast("/holonav/foot_pose",
                            bridge::PoseStampedToJson({foot.device_stamp, "map", foot.map_T_foot}));
        }
        if (server_latency_ms.size() < 100000)
          server_latency_ms.push_back(1000.0 * (Now() - in.frame_received_s));
      });
  if (!server->Start().ok) return 1;
  std::thread server_thread([&] { io.run(); });

  // 1. 60 Hz, 20 subscribers.
  std::vector<std::thread> subscribers;
  std::mutex mutex;
  std::vector<double> latencies_ms;
  std::atomic<bool> done{false};
  for (int s = 0; s < 20; ++s) {
    subscribers.emplace_back([&, s] {
      boost::asio::io_context client_io;
      auto ws = Client(client_io, server->Port(), pairing->Token());
      ws->write(
          boost::asio::buffer(std::string(R"({"op":"subscribe","topic":"/holonav/foot_pose"})")));
      beast::error_code ec;
      while (!done) {
        beast::flat_buffer buffer;
        ws->read(buffer, ec);
        if (ec) break;
        const double arrived = Now();
        const json j = json::parse(beast::buffers_to_string(buffer.data()), nullptr, false);
        if (j.is_discarded() || !j.contains("msg")) continue;
        const double sent = j["msg"]["header"]["stamp"]["secs"].get<double>() +
                            1e-9 * j["msg"]["header"]["stamp"]["nsecs"].get<double>();
        std::lock_guard<std::mutex> lock(mutex);
        latencies_ms.push_back(1000.0 * (arrived - sent));
      }
      (void)s;
    });
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  boost::asio::io_context device_io;
  auto device = Client(device_io, server->Port(), pairing->Token());
  const double start = Now();
  for (int k = 0; Now() - start < seconds; ++k) {
    const double target = start + k / 60.0;
    while (Now() < target) std::this_thread::sleep_for(std::chrono::microseconds(200));
    device->write(boost::asio::buffer(PoseMessage(Now())));
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  std::vector<double> latency;
  {
    std::lock_guard<std::mutex> lock(mutex);
    latency = latencies_ms;
  }
  std::promise<std::vector<double>> server_side_promise;
  boost::asio::post(io, [&] {
    server_side_promise.set_value(server_latency_ms);
    server_latency_ms.clear();
  });
  const std::vector<double> server_side = server_side_promise.get_future().get();
  std::printf("## HoloLens bridge (holonav-bench-bridge --flood %d --seconds %.0f)\n\n", flood,
              seconds);
  std::printf(
      "60 Hz device, 20 subscribers, server side (frame read -> decoded, localized, foot pose\n"
      "queued for all 20 subscribers): p50 %.3f ms, p99 %.3f ms over %zu poses\n\n",
      bench::Percentile(server_side, 0.5), bench::Percentile(server_side, 0.99),
      server_side.size());
  std::printf(
      "60 Hz device, 20 subscribers, %.0f s: %zu foot poses delivered (%zu expected); end-to-end "
      "latency\n"
      "(device send -> bridge -> localizer -> subscriber) p50 %.3f ms, p99 %.3f ms, max %.3f "
      "ms\n\n",
      seconds, latency.size(), static_cast<std::size_t>(20 * 60 * seconds),
      bench::Percentile(latency, 0.5), bench::Percentile(latency, 0.99),
      latency.empty() ? NAN : *std::max_element(latency.begin(), latency.end()));

  // 2. Flood from the device (the subscribers still connected).
  const long before = accepted.load();
  const double flood_start = Now();
  const double base = flood_start + 1000.0;  // stamps increase
  for (int k = 0; k < flood; ++k) device->write(boost::asio::buffer(PoseMessage(base + k * 1e-4)));
  while (accepted.load() - before < flood && Now() - flood_start < 120.0)
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  const double flood_s = Now() - flood_start;
  std::printf(
      "flood: %d poses sent back to back; %ld accepted in %.2f s = %.0f accepted poses/s on one "
      "server thread\n"
      "(each also localized and broadcast to the 20 subscribers); peak memory of the whole process "
      "%ld MiB\n",
      flood, accepted.load() - before, flood_s, (accepted.load() - before) / flood_s,
      PeakKiB() / 1024);

  done = true;
  device.reset();
  boost::asio::post(io, [&] { server->Stop(); });
  server_thread.join();
  for (auto& t : subscribers) t.join();
  return 0;
}
