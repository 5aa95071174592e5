// holonav-bench-companion: the simulated companion app (hololens-bridge/companion-sim, the C++
// client the simulator uses) against a running `holonav --sim --no-companion`, measured as
// tests/bench/companion_bench.sh measures the C# companion core: poses sent at --rate Hz for
// --seconds, the rate achieved, and the round trip of each pose to its echo on
// /holonav/device_pose (the bridge broadcasts every accepted pose at once, stamped as sent).
// The echo is read on a second connection (the simulated app's own socket is write-only); the
// C# core reads it on its own connection.
//   holonav-bench-companion --port P --token T [--seconds 10] [--rate 60]
// Prints one JSON line: {"pose_rate_hz", "poses_sent", "echoes", "echo_latency_ms_median",
// "echo_latency_ms_p95"}.
#include <algorithm>
#include <atomic>
#include <boost/asio/connect.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/websocket.hpp>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <thread>

#include "companion-sim/companion_app.h"
#include "geometry/rigid_transform.h"

namespace {
namespace beast = boost::beast;
using tcp = boost::asio::ip::tcp;
double Now() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}
}  // namespace

int main(int argc, char** argv) {
  using namespace holonav;
  int port = 0;
  std::string token;
  double seconds = 10.0, rate = 60.0;
  for (int i = 1; i + 1 < argc; i += 2) {
    if (!std::strcmp(argv[i], "--port"))
      port = std::atoi(argv[i + 1]);
    else if (!std::strcmp(argv[i], "--token"))
      token = argv[i + 1];
    else if (!std::strcmp(argv[i], "--seconds"))
      seconds = std::atof(argv[i + 1]);
    else if (!std::strcmp(argv[i], "--rate"))
      rate = std::atof(argv[i + 1]);
  }
  if (port <= 0 || token.empty() || seconds <= 0 || rate <= 0) {
    std::fprintf(stderr,
                 "usage: holonav-bench-companion --port P --token T [--seconds S] [--rate HZ]\n");
    return 2;
  }
  // The echo reader.
  boost::asio::io_context io;
  beast::websocket::stream<tcp::socket> echo(io);
  tcp::resolver resolver(io);
  boost::asio::connect(echo.next_layer(), resolver.resolve("127.0.0.1", std::to_string(port)));
  echo.handshake("127.0.0.1", "/?token=" + token);
  echo.write(boost::asio::buffer(
      std::string(R"({"op":"subscribe","topic":"/holonav/device_pose","queue_length":100})")));
  std::mutex mutex;
  std::map<long long, double> sent_at;  // stamp in ms -> send time
  std::vector<double> latencies;
  std::atomic<bool> done{false};
  std::thread reader([&] {
    beast::error_code ec;
    while (!done) {
      beast::flat_buffer buffer;
      echo.read(buffer, ec);
      if (ec) break;
      const auto j = nlohmann::json::parse(beast::buffers_to_string(buffer.data()), nullptr, false);
      if (!j.is_object() || j.value("topic", "") != "/holonav/device_pose") continue;
      const auto& stamp = j["msg"]["header"]["stamp"];
      const long long key =
          stamp["secs"].get<long long>() * 1000 + std::llround(stamp["nsecs"].get<double>() / 1e6);
      std::lock_guard<std::mutex> lock(mutex);
      if (auto it = sent_at.find(key); it != sent_at.end()) latencies.push_back(Now() - it->second);
    }
  });
  bridge::CompanionOptions options;
  options.port = static_cast<unsigned short>(port);
  options.token = token;
  options.ros_sharp_frames = false;  // text frames, as the C# core sends
  bridge::CompanionApp app(options);
  if (Status s = app.Connect(); !s.ok) {
    std::fprintf(stderr, "holonav-bench-companion: %s\n", s.message.c_str());
    return 1;
  }
  const double start = Now();
  long sent = 0;
  for (double next = start; Now() - start < seconds; next += 1.0 / rate) {
    const double t = Now() - start;
    localization::DeviceSample sample;
    sample.stamp = 2000.0 + std::round(t * 1000.0) / 1000.0;  // ms steps: exact echo keys
    sample.world_T_device =
        geometry::FromPlanar(0.02 * std::sin(0.5 * t), 0.0, 0.3 * std::sin(0.5 * t));
    sample.world_T_device.translation().z() = 1.2;
    {
      std::lock_guard<std::mutex> lock(mutex);
      sent_at[std::llround(sample.stamp * 1000.0)] = Now();
    }
    if (!app.PublishPose(sample).ok) break;
    ++sent;
    std::this_thread::sleep_until(std::chrono::steady_clock::time_point(
        std::chrono::duration_cast<std::chrono::steady_clock::duration>(
            std::chrono::duration<double>(next + 1.0 / rate))));
  }
  const double streamed = Now() - start;
  // The last echoes: wait until they stop coming (at most a second).
  for (std::size_t before = 0, tries = 0; tries < 50; ++tries) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    std::lock_guard<std::mutex> lock(mutex);
    if (latencies.size() == before && latencies.size() >= static_cast<std::size_t>(sent)) break;
    before = latencies.size();
  }
  done = true;
  beast::error_code ignored;
  echo.next_layer().shutdown(tcp::socket::shutdown_both, ignored);  // wakes the blocked read
  reader.join();
  echo.next_layer().close(ignored);
  std::sort(latencies.begin(), latencies.end());
  auto pct = [&](double f) {
    return latencies.empty()
               ? NAN
               : 1000.0 * latencies[std::min(latencies.size() - 1,
                                             static_cast<std::size_t>(f * latencies.size()))];
  };
  std::printf(
      "{\"pose_rate_hz\": %.1f, \"poses_sent\": %ld, \"echoes\": %zu, \"echo_latency_ms_median\": "
      "%.2f, \"echo_latency_ms_p95\": %.2f}\n",
      sent / streamed, sent, latencies.size(), pct(0.5), pct(0.95));
  return 0;
}
